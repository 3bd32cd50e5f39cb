#!/usr/bin/env bash
# Servo-loop benchmark: `asv sim` with the default scenario (both cameras rendered and detected every
# step, stereo pose, vpServo), once on every core and once on one core (`taskset -c 0`), and side by
# side the same scenario with --plain-scene (the tag alone on a uniform field, the loop before the
# realistic scene); prints the run's figures from its summary.json and log.csv: steps to
# convergence, simulated time, the initial and final (estimated and TRUE) errors, the controller's
# calibration, steps per second, and the median time of each part of a step. A fourth run draws
# every detection region whole (render.sparse_regions: false) to compare with the sparse regions.
# Usage: bench/servo.sh [BUILD_DIR] [SCENARIO]   (default build, config/scenario/default.yaml)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
asv="${1:-$root/build}/bin/asv"
scenario="${2:-$root/config/scenario/default.yaml}"
[ -x "$asv" ] || { echo "bench/servo.sh: $asv missing: build first (scripts/build.sh)" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$asv" sim --config "$scenario" --out "$work/all" --json > /dev/null
taskset -c 0 "$asv" sim --config "$scenario" --out "$work/one" --json > /dev/null
"$asv" sim --config "$scenario" --out "$work/plain" --json --plain-scene > /dev/null
# The loop as it was before the realistic scene: the scenario without its render block (no
# noise, the tag alone), paths made absolute.
python3 - "$scenario" "$work/before.yaml" <<'PY'
import os, re, sys
src, dst = sys.argv[1], sys.argv[2]
text = open(src).read()
text = re.sub(r"(?m)^render:\n(?:[ #].*\n|\n)*", "supersample: 1\ndetector_decimate: 2\n", text)
text = text.replace("../", os.path.dirname(os.path.abspath(src)) + "/../")
open(dst, "w").write(text)
PY
"$asv" sim --config "$work/before.yaml" --out "$work/before" --json > /dev/null
# The same scenario with every detection region drawn whole (render.sparse_regions: false), the
# loop before the regions were drawn as only the pixels the detector reads: the same detections.
python3 - "$scenario" "$work/dense.yaml" <<'PY'
import os, re, sys
src, dst = sys.argv[1], sys.argv[2]
text = open(src).read()
if not re.search(r"(?m)^render:", text):
    text += "\nrender:\n  sparse_regions: false\n"
else:
    text = re.sub(r"(?m)^render:\n", "render:\n  sparse_regions: false\n", text, count=1)
text = text.replace("../", os.path.dirname(os.path.abspath(src)) + "/../")
open(dst, "w").write(text)
PY
"$asv" sim --config "$work/dense.yaml" --out "$work/dense" --json > /dev/null
python3 - "$work/all" "$work/one" "$(nproc)" "$work/plain" "$work/before" "$work/dense" <<'PY'
import csv, json, sys
all_dir, one_dir, cores, plain_dir, before_dir, dense_dir = sys.argv[1:7]
dense = json.load(open(f"{dense_dir}/summary.json"))
s = json.load(open(f"{all_dir}/summary.json"))
one = json.load(open(f"{one_dir}/summary.json"))
plain = json.load(open(f"{plain_dir}/summary.json"))
before = json.load(open(f"{before_dir}/summary.json"))
first = next(csv.DictReader(open(f"{all_dir}/log.csv")))
e, t = s["final_estimated_error"], s["final_true_error"]
print("| figure | value |\n|---|---|")
print(f"| converged | {'yes' if s['converged'] else 'no'}, {s['iterations']} steps ({s['sim_time_s']:.1f} s simulated) |")
print(f"| initial TRUE error | {float(first['true_t_mm']):.0f} mm / {float(first['true_r_deg']):.1f} deg |")
print(f"| final estimated error | {e['translation_mm']:.2f} mm / {e['rotation_deg']:.3f} deg |")
print(f"| final TRUE error | {t['translation_mm']:.2f} mm / {t['rotation_deg']:.3f} deg |")
print(f"| controller's rig | {s['calibration']} |")
print(f"| steps per second, {cores} cores | {s['steps_per_second']:.1f} |")
print(f"| steps per second, 1 core (taskset -c 0) | {one['steps_per_second']:.1f} ({one['iterations']} steps) |")
sc = s["scene"]
print(f"| scene | {sc['photos']} photographs, {sc['distractors']} distractor tags; {sc['foreign_detections_ignored']} foreign detections ignored "
      f"({sc['wrong_size_detections_ignored']} of the target's id and the wrong size), {sc['ambiguous_frames']} ambiguous frames |")
pt = plain["final_true_error"]
print(f"| plain scene (--plain-scene), {cores} cores | {plain['steps_per_second']:.1f} steps per second, {plain['iterations']} steps, "
      f"final TRUE error {pt['translation_mm']:.2f} mm / {pt['rotation_deg']:.3f} deg |")
bt = before["final_true_error"]
print(f"| before the realistic scene (no render block: the tag alone, no noise), {cores} cores | {before['steps_per_second']:.1f} steps per second, "
      f"{before['iterations']} steps, final TRUE error {bt['translation_mm']:.2f} mm / {bt['rotation_deg']:.3f} deg |")
dt = dense["final_true_error"]
print(f"| regions drawn whole (render.sparse_regions: false), {cores} cores | {dense['steps_per_second']:.1f} steps per second, "
      f"{dense['iterations']} steps, final TRUE error {dt['translation_mm']:.2f} mm / {dt['rotation_deg']:.3f} deg |")
print(f"| regions drawn sparse | {sc['sparse_regions']} of the run's regions, {sc['sparse_redrawn']} of them drawn again whole |")
print(f"| sparse / whole regions steps per second | {s['steps_per_second'] / dense['steps_per_second']:.2f} |")
print(f"| realistic / plain steps per second | {s['steps_per_second'] / plain['steps_per_second']:.2f} |")
print(f"| realistic / before steps per second | {s['steps_per_second'] / before['steps_per_second']:.2f} |")
print("\nMedian time per step (ms; render and detect: the slower camera; capture: both cameras on their threads):\n")
keys = ["render_ms", "detect_ms", "capture_ms", "reacquire_ms", "estimate_ms", "control_ms", "observer_ms", "step_ms"]
print("| run | " + " | ".join(k[:-3] for k in keys) + " |\n|---|" + "---|" * len(keys))
for name, run in (("realistic", s), ("regions whole", dense), ("plain", plain), ("before", before)):
    print(f"| {name} | " + " | ".join(f"{run['step_time_ms'][k]:.3f}" for k in keys) + " |")
PY
