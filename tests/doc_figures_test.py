#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-2.0-or-later
"""Every figure a doc quotes from a run of `asv` is that run's current output.

A quoted figure is marked in the markdown as
    <!-- figure: RUN .json.path [FORMAT] -->VALUE<!-- /figure -->
RUN names one of the runs below (each a deterministic `asv ... --json`), the path walks its JSON,
FORMAT (printf style, default %s) formats the value; the text between the markers must equal it, or
for a real number be within its noise: 2% or one unit of the last digit quoted (the same run on
another instruction set, AVX-512 or AVX2, rounds differently and the servo loop amplifies it).
Usage: doc_figures_test.py ASV_EXE SOURCE_DIR"""
import json
import pathlib
import re
import subprocess
import sys
import tempfile

RUNS = {
    "sim": ["sim", "--json", "--config", "config/scenario/default.yaml"],
    "sim-pbvs": ["sim", "--json", "--controller", "pbvs", "--config", "config/scenario/default.yaml"],
    "sim-panda": ["sim", "--json", "--config", "config/scenario/panda.yaml"],
}
MARK = re.compile(r"<!-- figure: (\S+) (\S+)(?: (\S+))? -->(.*?)<!-- /figure -->", re.S)


def close(value, text):
    if not isinstance(value, float):
        return False
    try:
        quoted = float(text)
    except ValueError:
        return False
    digits = len(text.split(".")[1]) if "." in text else 0
    return abs(quoted - value) <= max(0.02 * abs(value), 10.0 ** -digits)


def main(exe, src):
    src = pathlib.Path(src)
    quoted = []
    for doc in sorted(src.glob("docs/*.md")) + [src / "README.md"]:
        for m in MARK.finditer(doc.read_text(encoding="utf-8")):
            quoted.append((doc.relative_to(src), *m.groups()))
    if not quoted:
        sys.exit("no quoted figure found in docs/")
    unknown = sorted({q[1] for q in quoted} - RUNS.keys())
    if unknown:
        sys.exit(f"unknown run(s) {unknown}: known {sorted(RUNS)}")
    outputs = {}
    with tempfile.TemporaryDirectory() as out:
        for run in sorted({q[1] for q in quoted}):
            args = [exe] + RUNS[run] + ["--out", f"{out}/{run}"]
            r = subprocess.run(args, cwd=src, capture_output=True, text=True)
            if r.returncode not in (0, 3):
                sys.exit(f"{' '.join(args)}: exit {r.returncode}\n{r.stderr}")
            outputs[run] = json.loads(r.stdout)
    failed = 0
    for doc, run, path, fmt, text in quoted:
        value = outputs[run]
        for key in path.strip(".").split("."):
            value = value[key]
        want = (fmt or "%s") % value
        if text.strip() != want and not close(value, text.strip()):
            print(f"{doc}: {run} {path} is {want}, the doc says {text.strip()}")
            failed += 1
    print(f"{len(quoted)} quoted figures, {failed} stale")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
