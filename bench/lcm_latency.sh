#!/usr/bin/env bash
# LCM benchmark: the four nodes as processes over udpm inside a namespace (asv launch, recorded by
# lcm-logger), then from the log: image capture -> joint command latency (joint_command_t.utime -
# pose_utime; both stamps are taken by the nodes on this host's clock), joint_state rate and loss
# (seq gaps), camera frame rate. Two runs side by side: normal scheduling, and `asv launch --realtime`
# (SCHED_FIFO nodes). Usage: bench/lcm_latency.sh [BUILD_DIR] [CSV_DIR]   (root: ip netns, SCHED_FIFO)
# CSV_DIR gets lcm_latency_MODE.csv (each frame's latency, sorted, with its cumulative fraction).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
csv_dir="${2:-}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
for mode in normal realtime; do
  args=""
  [ "$mode" = realtime ] && args="--realtime"
  ASV_LAUNCH_ARGS="$args" bash "$root/tests/integration/lcm_netns_test.sh" "$build/bin/asv" "$root/config/scenario/default.yaml" \
    "$work/$mode" launch >/dev/null 2>&1
  echo "#### asv launch $args ($mode scheduling)"
  echo
  python3 - "$work/$mode/run.jsonl" "${csv_dir:+$csv_dir/lcm_latency_$mode.csv}" <<'PY'
import json, sys
lat, states, frames = [], [], []
for line in open(sys.argv[1]):
    m = json.loads(line)
    if m["channel"] == "ASV_JOINT_COMMAND" and m["pose_utime"] > 0:
        lat.append((m["utime"] - m["pose_utime"]) / 1000)
    elif m["channel"] == "ASV_JOINT_STATE":
        states.append((m["seq"], m["utime"]))
    elif m["channel"] == "ASV_FEATURES_C1":
        frames.append(m["utime"])
lat.sort()
if len(sys.argv) > 2 and sys.argv[2]:
    with open(sys.argv[2], "w") as f:
        f.write("latency_ms,cumulative_fraction\n")
        for i, v in enumerate(lat):
            f.write(f"{v:.4f},{(i + 1) / len(lat):.5f}\n")
q = lambda p: lat[min(len(lat) - 1, int(p * len(lat)))]
span = states[-1][0] - states[0][0] + 1
print("| figure | value |\n|---|---|")
print(f"| capture -> joint command (ms), {len(lat)} frames | p50 {q(.5):.2f}, p99 {q(.99):.2f}, max {lat[-1]:.2f} |")
print(f"| joint_state received / sent (seq span) | {len(states)} / {span} ({100 * (1 - len(states) / span):.2f} % lost) |")
print(f"| joint_state rate | {(len(states) - 1) / ((states[-1][1] - states[0][1]) * 1e-6):.0f} Hz |")
print(f"| camera frame rate | {(len(frames) - 1) / ((frames[-1] - frames[0]) * 1e-6):.1f} Hz |")
PY
  echo
done
