#!/usr/bin/env bash
# Servo-loop benchmark: `asv sim` with the default scenario (both cameras rendered and detected every
# step, stereo pose, vpServo), once on every core and once on one core (`taskset -c 0`); prints the
# run's figures from its summary.json and log.csv: steps to convergence, simulated time, the initial
# and final (estimated and TRUE) errors, the controller's calibration, and steps per second.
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
python3 - "$work/all" "$work/one" "$(nproc)" <<'PY'
import csv, json, sys
all_dir, one_dir, cores = sys.argv[1], sys.argv[2], sys.argv[3]
s = json.load(open(f"{all_dir}/summary.json"))
one = json.load(open(f"{one_dir}/summary.json"))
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
PY
