#!/usr/bin/env bash
# LCM benchmark: the four nodes as processes over udpm inside a namespace (asv launch, recorded by
# lcm-logger), then from the log: image capture -> joint command latency (joint_command_t.utime -
# pose_utime; both stamps are taken by the nodes on this host's clock), joint_state rate and loss
# (seq gaps), camera frame rate. Usage: bench/lcm_latency.sh [BUILD_DIR]   (root: ip netns)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
bash "$root/tests/integration/lcm_netns_test.sh" "$build/bin/asv" "$root/config/scenario/default.yaml" "$work" launch >/dev/null 2>&1
python3 - "$work/run.jsonl" <<'PY'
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
q = lambda p: lat[min(len(lat) - 1, int(p * len(lat)))]
span = states[-1][0] - states[0][0] + 1
print("| figure | value |\n|---|---|")
print(f"| capture -> joint command (ms), {len(lat)} frames | p50 {q(.5):.2f}, p99 {q(.99):.2f}, max {lat[-1]:.2f} |")
print(f"| joint_state received / sent (seq span) | {len(states)} / {span} ({100 * (1 - len(states) / span):.2f} % lost) |")
print(f"| joint_state rate | {(len(states) - 1) / ((states[-1][1] - states[0][1]) * 1e-6):.0f} Hz |")
print(f"| camera frame rate | {(len(frames) - 1) / ((frames[-1] - frames[0]) * 1e-6):.1f} Hz |")
PY
