#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-2.0-or-later
# asv.StereoRig.reconstruct on N pixel pairs from Python, side by side with the C++ batch
# (build/bin/asv_bench_batch) on the same pixels and rig in the same run; best of R runs each.
# Usage: PYTHONPATH=build/python /usr/bin/python3 bench/python_bench.py [--points N] [--repeat R] [--build DIR]
# Prints a markdown table and the ratio Python / C++ (target: <= 1.3).
import argparse
import json
import pathlib
import subprocess
import tempfile
import time

import numpy as np

import asv

root = pathlib.Path(__file__).resolve().parents[1]
ap = argparse.ArgumentParser()
ap.add_argument("--points", type=int, default=1_000_000)
ap.add_argument("--repeat", type=int, default=5)
ap.add_argument("--build", default=str(root / "build"))
args = ap.parse_args()

with tempfile.TemporaryDirectory() as tmp:
    rig_file = pathlib.Path(tmp) / "rig.yaml"
    cams = root / "config" / "cameras"
    rig_file.write_text(f"camera1: {cams / 'paper_c1.yaml'}\ncamera2: {cams / 'paper_c2.yaml'}\n"
                        "c2Mc1: {translation_m: [-0.12, 0.01, 0.004], euler_xyz_deg: [1.0, -8.0, 0.5]}\n")
    rig = asv.StereoRig.load(str(rig_file))
    rng = np.random.default_rng(7)
    pixels = np.column_stack([rng.uniform(300, 980, args.points), rng.uniform(250, 780, args.points),
                              rng.uniform(300, 980, args.points), rng.uniform(250, 780, args.points)])
    pixel_file = pathlib.Path(tmp) / "pixels.f64"
    pixels.tofile(pixel_file)
    rows = []
    for method in ("paper", "lsq", "auto"):
        for threads in (1, 2):
            best = float("inf")
            for _ in range(args.repeat):
                t0 = time.perf_counter()
                rig.reconstruct(pixels, method=method, threads=threads)
                best = min(best, time.perf_counter() - t0)
            ref = json.loads(subprocess.run([f"{args.build}/bin/asv_bench_batch", str(rig_file), str(pixel_file), "--method", method,
                                             "--threads", str(threads), "--repeat", str(args.repeat)],
                                            check=True, capture_output=True, text=True).stdout)
            rows.append((method, threads, best * 1e3, ref["best_ms"]))

print(f"{args.points} pixel pairs, best of {args.repeat} runs each; Python: rig.reconstruct on an (N, 4) array "
      "(read in place, strided); C++: reconstructBatch on SoA buffers.\n")
print("| method | threads | Python (ms) | C++ batch (ms) | Python / C++ |\n|---|---|---|---|---|")
for method, threads, py_ms, cpp_ms in rows:
    print(f"| {method} | {threads} | {py_ms:.1f} | {cpp_ms:.1f} | {py_ms / cpp_ms:.2f} |")
worst = max(p / c for _, _, p, c in rows)
print(f"\nworst ratio {worst:.2f} (target <= 1.3): {'met' if worst <= 1.3 else 'NOT met'}")
