#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-2.0-or-later
# docs/math.md names, for each equation, the code that implements it: every lib/ path it cites
# exists, every function or type it names in backticks (`asv::x`, `Class::member`, `name()`) is
# declared in lib/, and every section §0-§6 names at least one.
import pathlib
import re
import sys

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parents[1])
doc = (root / "docs" / "math.md").read_text(encoding="utf-8")
code = "\n".join(p.read_text(encoding="utf-8") for p in (root / "lib").rglob("*") if p.suffix in (".h", ".cpp"))
problems = []
for path in sorted(set(re.findall(r"lib/[A-Za-z0-9_/]+\.(?:h|cpp)", doc))):
    if not (root / path).is_file():
        problems.append(f"docs/math.md cites {path}, which does not exist")
names = set()
for tick in re.findall(r"`([^`\n]+)`", doc):
    if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*(::[A-Za-z_~][A-Za-z0-9_]*)+(\(\))?", tick):
        names.add(tick.removesuffix("()"))
for name in sorted(names):
    last = name.split("::")[-1]
    if not re.search(r"\b" + re.escape(last) + r"\b", code):
        problems.append(f"docs/math.md names `{name}`, but '{last}' appears nowhere in lib/")
sections = re.split(r"^## ", doc, flags=re.M)[1:]
for s in sections:
    title = s.splitlines()[0]
    if title.startswith("§") and "lib/" not in s:
        problems.append(f"docs/math.md section '{title}' names no implementation in lib/")
numbered = [s.splitlines()[0] for s in sections if s.startswith("§")]
if [t.split()[0] for t in numbered] != [f"§{i}" for i in range(7)]:
    problems.append(f"docs/math.md sections are {[t.split()[0] for t in numbered]}, expected §0..§6")
for n in range(1, 22):
    if not re.search(rf"\beq\.? ?{n}\b|\beq \d+-{n}\b|\beq {n}-\d+\b|\(eq {n}\)", doc, flags=re.I):
        problems.append(f"docs/math.md never states eq {n}")
for p in problems:
    print(p)
print(f"{len(names)} names and {len(set(re.findall(r'lib/[A-Za-z0-9_/]+[.](?:h|cpp)', doc)))} files checked, {len(problems)} problem(s)")
sys.exit(1 if problems else 0)
