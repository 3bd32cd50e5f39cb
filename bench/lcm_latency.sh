#!/usr/bin/env bash
# LCM benchmark: the four nodes as processes over udpm inside a namespace (asv launch, recorded by
# lcm-logger), then from the log: image capture -> joint command latency (joint_command_t.utime -
# pose_utime; both stamps are taken by the nodes on this host's clock), joint_state rate and loss
# (seq gaps), its rate while servoing (first to last joint command) and its largest gap, camera
# frame rate. Two modes side by side: normal scheduling, and `asv launch --realtime` (SCHED_FIFO
# nodes). With ASV_LCM_RUNS=N (default 1) each mode runs N times: the table is the first run's, and
# a line under it gives each figure's range over the N runs.
# Usage: bench/lcm_latency.sh [BUILD_DIR] [CSV_DIR]   (root: ip netns, SCHED_FIFO)
# CSV_DIR gets lcm_latency_MODE.csv (the first run's latency of each frame, sorted, with its
# cumulative fraction).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
csv_dir="${2:-}"
runs="${ASV_LCM_RUNS:-1}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
for mode in normal realtime; do
  args=""
  [ "$mode" = realtime ] && args="--realtime"
  logs=()
  for run in $(seq 1 "$runs"); do
    ASV_LAUNCH_ARGS="$args" bash "$root/tests/integration/lcm_netns_test.sh" "$build/bin/asv" "$root/config/scenario/default.yaml" \
      "$work/$mode-$run" launch >/dev/null 2>&1
    logs+=("$work/$mode-$run/run.jsonl")
  done
  echo "### asv launch $args ($mode scheduling)"
  echo
  python3 - "${csv_dir:+$csv_dir/lcm_latency_$mode.csv}" "${logs[@]}" <<'PY'
import json, sys

def figures(log):
    lat, states, frames, commands = [], [], [], []
    for line in open(log):
        m = json.loads(line)
        if m["channel"] == "ASV_JOINT_COMMAND":
            commands.append(m["utime"])
            if m["pose_utime"] > 0:
                lat.append((m["utime"] - m["pose_utime"]) / 1000)
        elif m["channel"] == "ASV_JOINT_STATE":
            states.append((m["seq"], m["utime"]))
        elif m["channel"] == "ASV_FEATURES_C1":
            frames.append(m["utime"])
    lat.sort()
    q = lambda p: lat[min(len(lat) - 1, int(p * len(lat)))]
    span = states[-1][0] - states[0][0] + 1
    servo = [u for _, u in states if min(commands) <= u <= max(commands)]
    return {
        "lat": lat, "frames": len(lat), "p50": q(.5), "p99": q(.99), "max": lat[-1],
        "received": len(states), "span": span, "lost": 100 * (1 - len(states) / span),
        "rate": (len(states) - 1) / ((states[-1][1] - states[0][1]) * 1e-6),
        "servo_rate": (len(servo) - 1) / ((servo[-1] - servo[0]) * 1e-6),
        "gap": max(b[1] - a[1] for a, b in zip(states, states[1:])) / 1000,
        "camera": (len(frames) - 1) / ((frames[-1] - frames[0]) * 1e-6),
    }

csv, logs = sys.argv[1], sys.argv[2:]
runs = [figures(log) for log in logs]
f = runs[0]
if csv:
    with open(csv, "w") as out:
        out.write("latency_ms,cumulative_fraction\n")
        for i, v in enumerate(f["lat"]):
            out.write(f"{v:.4f},{(i + 1) / len(f['lat']):.5f}\n")
print("| figure | value |\n|---|---|")
print(f"| capture -> joint command (ms), {f['frames']} frames | p50 {f['p50']:.2f}, p99 {f['p99']:.2f}, max {f['max']:.2f} |")
print(f"| joint_state received / sent (seq span) | {f['received']} / {f['span']} ({f['lost']:.2f} % lost) |")
print(f"| joint_state rate | {f['rate']:.0f} Hz |")
print(f"| joint_state rate while servoing (first to last joint command) | {f['servo_rate']:.0f} Hz |")
print(f"| largest joint_state gap | {f['gap']:.1f} ms |")
print(f"| camera frame rate | {f['camera']:.1f} Hz |")
if len(runs) > 1:
    r = lambda k, fmt: f"{min(x[k] for x in runs):{fmt}}-{max(x[k] for x in runs):{fmt}}"
    print(f"\nOver {len(runs)} runs: p50 {r('p50', '.2f')} ms, p99 {r('p99', '.2f')} ms, max {r('max', '.2f')} ms; "
          f"joint_state lost {r('lost', '.2f')} %, rate {r('rate', '.0f')} Hz ({r('servo_rate', '.0f')} Hz while servoing), "
          f"largest gap {r('gap', '.1f')} ms; camera {r('camera', '.1f')} Hz.")
PY
  echo
done
