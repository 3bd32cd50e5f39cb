#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-2.0-or-later
# The rooms of lib/ (docs/architecture.md): a room includes only rooms of a lower level, so no two
# rooms include each other. Fails naming each include that breaks the rule.
import pathlib
import re
import sys

LEVELS = {
    "geometry": 0,
    "numerics": 1, "io": 1,
    "robot": 2, "camera": 2, "capture": 2,
    "calibration": 3, "stereo": 3, "vision": 3,
    "servo": 4,
    "sim": 5, "json": 5,
    "paper": 6, "messaging": 6,
}

lib = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parents[1] / "lib")
include = re.compile(r'^\s*#\s*include\s+"([a-z_]+)/[^"]+"', re.M)
problems = []
rooms_seen = set()
for path in sorted(lib.rglob("*")):
    if path.suffix not in (".h", ".cpp") or path.parent == lib:
        continue
    room = path.relative_to(lib).parts[0]
    rooms_seen.add(room)
    if room not in LEVELS:
        problems.append(f"{path}: room '{room}' has no level in tests/rooms_test.py (and docs/architecture.md)")
        continue
    for other in include.findall(path.read_text(encoding="utf-8")):
        if other == room:
            continue
        if other not in LEVELS:
            problems.append(f"{path}: includes '{other}/', which is not a room of lib/")
        elif LEVELS[other] >= LEVELS[room]:
            problems.append(f"{path}: room '{room}' (level {LEVELS[room]}) includes '{other}/' (level {LEVELS[other]}): "
                            "a room may only include rooms below it")
missing = sorted(set(LEVELS) - rooms_seen)
if missing:
    problems.append(f"rooms listed but absent from {lib}: {', '.join(missing)}")
for p in problems:
    print(p)
print(f"{len(rooms_seen)} rooms checked, {len(problems)} problem(s)")
sys.exit(1 if problems else 0)
