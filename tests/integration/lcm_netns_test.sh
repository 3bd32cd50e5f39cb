#!/usr/bin/env bash
# Multi-process LCM tests, inside network namespaces this script creates (never the host's
# interfaces): (1) asv launch servos to convergence as four processes, recorded by lcm-logger;
# (2) lcm-logplayer replays the recorded features into the estimator alone: the same poses;
# (3) kill -9 of the controller mid-run: the robot stops within 100 ms (nodes real-time, as
# asv launch --realtime runs them; their SCHED_FIFO priorities are checked); (4) hostile: raw UDP
# datagrams below LCM's API (lcm_udp_fuzz.py: garbage, forged short messages and fragments) while
# the four nodes servo: they converge and none dies.
# (5) tracking: CONFIG's moving target over the four nodes (the estimator's target_state_t, the
# controller's 1 kHz tracking law), scored from the truth channel, against the same scenario
# in-process (asv sim): both tracked, RMS errors within 1.5x of each other; with camera joints, the
# heads' readings and gaze commands in the log, camera 1's pan turning.
# (6) footage: a rendered sequence (ASV_RENDER_FOOTAGE writes it) through asv launch --source: the
# launch ends with the footage, and the estimator's poses in the log are asv track's on the frames.
# Usage: lcm_netns_test.sh ASV_EXE CONFIG WORKDIR [part...]   (parts: launch replay kill hostile tracking footage; default the first four)
# Environment: ASV_LAUNCH_ARGS, extra arguments for asv launch (e.g. --realtime); ASV_RENDER_FOOTAGE,
# the footage renderer (tests/support/render_footage.cpp) for the footage part.
set -euo pipefail
asv="$1"; config="$2"; work="$3"; shift 3
parts="${*:-launch replay kill hostile}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
mkdir -p "$work"
url='udpm://239.255.76.67:7667?ttl=0'
# shellcheck source=netns_common.sh
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/netns_common.sh"
# Creates namespace asvt<pid>_<suffix> into $ns (not in a subshell: the cleanup list must see it).
newns() {
  ns="asvt$$_$1"
  ip netns add "$ns"
  namespaces+=("$ns")
  ip -n "$ns" link set lo up
  ip -n "$ns" route add 224.0.0.0/4 dev lo
  ip netns exec "$ns" sysctl -q -w net.core.rmem_max=8388608 >/dev/null 2>&1 || true
}
command -v ip >/dev/null || fail "iproute2 missing"
[ "$(id -u)" -eq 0 ] || fail "needs root for ip netns"

if [[ " $parts " == *" launch "* || " $parts " == *" replay "* ]]; then
  newns a
  rm -f "$work/run.lcmlog"
  ip netns exec "$ns" lcm-logger --lcm-url="$url&recv_buf_size=8388608" --quiet "$work/run.lcmlog" &
  logger=$!
  pids+=("$logger")
  sleep 0.3
  # shellcheck disable=SC2086
  ip netns exec "$ns" "$asv" launch --lcm-url "$url" --config "$config" --until-converged --timeout 60 --json ${ASV_LAUNCH_ARGS:-} \
    > "$work/launch.json" \
    || fail "asv launch did not converge: $(cat "$work/launch.json")"
  sleep 0.3
  kill -INT "$logger"; wait "$logger" || true
  grep -q "\"converged\": true" "$work/launch.json" || fail "launch: $(cat "$work/launch.json")"
  echo "launch: $(tr -d "\n " < "$work/launch.json")"
  # Every message in the log decodes as ours.
  "$asv" echo 'ASV_.*' --lcm-url "file://$work/run.lcmlog?speed=0" > "$work/run.jsonl"
  if grep -q '"error"' "$work/run.jsonl"; then fail "undecodable messages in the log"; fi
  channels="ASV_JOINT_STATE ASV_JOINT_COMMAND ASV_FEATURES_C1 ASV_FEATURES_C2 ASV_TARGET_POSE ASV_SERVO_STATUS"
  # Active cameras: the heads' readings and the gaze commands too, and the servoed frame (the
  # hand) ends within the in-process loop's bounds (1 mm / 0.2 deg).
  if grep -q "^camera[12]_joints:" "$config"; then
    channels="$channels ASV_CAMERA_JOINT_STATE ASV_CAMERA_JOINT_COMMAND"
    python3 - "$work/launch.json" <<'PY' || fail "active cameras over LCM: $(cat "$work/launch.json")"
import json, sys
e = json.load(open(sys.argv[1]))["final_true_error"]
print(f"active cameras over LCM: the hand's final TRUE error {e['translation_mm']:.3f} mm / {e['rotation_deg']:.3f} deg")
assert e["translation_mm"] <= 1.0 and e["rotation_deg"] <= 0.2, e
PY
  fi
  for c in $channels; do
    grep -q "\"channel\":\"$c\"" "$work/run.jsonl" || fail "no $c in the log"
  done
fi

if [[ " $parts " == *" replay "* ]]; then
  newns r
  rm -f "$work/replay.lcmlog"
  ip netns exec "$ns" lcm-logger --lcm-url="$url&recv_buf_size=8388608" --quiet "$work/replay.lcmlog" &
  logger=$!; pids+=("$logger")
  ip netns exec "$ns" "$asv" node estimator --lcm-url "$url" --config "$config" --json > "$work/estimator.json" 2> "$work/estimator.err" &
  est=$!; pids+=("$est")
  wait_ready "$work/estimator.err"
  sleep 0.2
  ip netns exec "$ns" lcm-logplayer --lcm-url="$url" --regexp='ASV_FEATURES_C.' --speed=1 "$work/run.lcmlog"
  sleep 0.5
  kill -TERM "$est"; wait "$est" || fail "estimator exit code"
  kill -INT "$logger"; wait "$logger" || true
  "$asv" echo ASV_TARGET_POSE --lcm-url "file://$work/run.lcmlog?speed=0" > "$work/poses_run.jsonl"
  "$asv" echo ASV_TARGET_POSE --lcm-url "file://$work/replay.lcmlog?speed=0" > "$work/poses_replay.jsonl"
  python3 - "$work/poses_run.jsonl" "$work/poses_replay.jsonl" <<'PY'
import json, sys
def load(f):
    out = {}
    for line in open(f):
        m = json.loads(line)
        out[m["seq"]] = (m["valid"], m["num_cameras"], m["translation_m"], m["quaternion_wxyz"], m["utime"])
    return out
run, replay = load(sys.argv[1]), load(sys.argv[2])
common = sorted(set(run) & set(replay))
if len(common) < 0.95 * len(run) or len(run) < 20:
    sys.exit(f"replay: {len(replay)} poses for {len(run)} recorded, {len(common)} in common")
diff = [s for s in common if run[s] != replay[s]]
if diff:
    sys.exit(f"replay: {len(diff)} of {len(common)} poses differ, first seq {diff[0]}: {run[diff[0]]} vs {replay[diff[0]]}")
print(f"replay: {len(common)} of {len(run)} poses identical bit for bit")
PY
fi

if [[ " $parts " == *" footage "* ]]; then
  [ -x "${ASV_RENDER_FOOTAGE:-}" ] || fail "footage: ASV_RENDER_FOOTAGE must name the footage renderer"
  rm -rf "$work/footage"
  "$ASV_RENDER_FOOTAGE" "$work/footage" 45 30
  src="images:$work/footage/f-%d.png?fps=30"
  footage_args=(--source "$src" --camera "$work/footage/camera.yaml" --target apriltag:36h11:0.1:0)
  "$asv" track --json "${footage_args[@]}" > "$work/track.json" || fail "asv track on the footage"
  newns f
  rm -f "$work/footage.lcmlog"
  ip netns exec "$ns" lcm-logger --lcm-url="$url&recv_buf_size=8388608" --quiet "$work/footage.lcmlog" &
  logger=$!; pids+=("$logger")
  sleep 0.3
  ip netns exec "$ns" "$asv" launch --lcm-url "$url" --config "$config" "${footage_args[@]}" --timeout 60 --json > "$work/footage_launch.json" \
    || fail "asv launch --source: $(cat "$work/footage_launch.json")"
  sleep 0.3
  kill -INT "$logger"; wait "$logger" || true
  grep -q '"outcome": "the footage ended"' "$work/footage_launch.json" || fail "launch --source: $(cat "$work/footage_launch.json")"
  "$asv" echo ASV_TARGET_POSE --lcm-url "file://$work/footage.lcmlog?speed=0" > "$work/footage_poses.jsonl"
  python3 - "$work/track.json" "$work/footage_poses.jsonl" <<'PY'
import json, sys
track = {f["index"]: f["cMo"] for f in json.load(open(sys.argv[1]))["frames"]}
loop = {}
for line in open(sys.argv[2]):
    m = json.loads(line)
    loop[m["seq"]] = m if m["valid"] else None
common = sorted(set(track) & set(loop))
if len(common) < 0.95 * len(track):
    sys.exit(f"footage: {len(loop)} poses over LCM for {len(track)} frames, {len(common)} in common")
worst = 0.0
for k in common:
    a, b = track[k], loop[k]
    if (a is None) != (b is None):
        sys.exit(f"footage: frame {k} detected by asv track: {a is not None}, over LCM: {b is not None}")
    if a is None:
        continue
    qa, qb = a["quaternion_wxyz"], b["quaternion_wxyz"]
    dot = abs(sum(x * y for x, y in zip(qa, qb)))
    worst = max([worst, 1.0 - dot] + [abs(x - y) for x, y in zip(a["translation_m"], b["translation_m"])])
if worst > 1e-12:
    sys.exit(f"footage: poses over LCM differ from asv track's by {worst:g}")
print(f"footage: {len(common)} of {len(track)} frames' poses over the four processes are asv track's (largest difference {worst:.1e})")
PY
fi

if [[ " $parts " == *" kill "* ]]; then
  newns k
  ip netns exec "$ns" "$asv" echo 'ASV_JOINT_STATE|ASV_JOINT_COMMAND' --lcm-url "$url" > "$work/states.jsonl" &
  echo_pid=$!; pids+=("$echo_pid")
  node_pids=()
  declare -A prio=([robot]=80 [cameras]=50 [estimator]=60 [controller]=70)
  rt=1
  chrt -f 1 true 2>/dev/null || rt=0  # root without a real-time budget (a container, cgroup v1)
  for kind in robot cameras estimator controller; do
    rt_args=()
    [ "$rt" = 1 ] && rt_args=(--rt-priority "${prio[$kind]}")
    ip netns exec "$ns" "$asv" node "$kind" --lcm-url "$url" --config "$config" "${rt_args[@]}" 2> "$work/$kind.err" &
    node_pids+=("$!"); pids+=("$!")
  done
  controller=${node_pids[3]}
  wait_ready "$work/robot.err" "$work/cameras.err" "$work/estimator.err" "$work/controller.err"
  if [ "$rt" = 1 ]; then
    # Every thread of every node (LCM's receive thread too: it delivers the messages).
    k=0
    for kind in robot cameras estimator controller; do
      for task in /proc/"${node_pids[$k]}"/task/*; do
        policy=$(chrt -p "$(basename "$task")" 2>/dev/null) || continue  # a thread that has just ended
        grep -q "SCHED_FIFO" <<< "$policy" && grep -q "priority: ${prio[$kind]}\$" <<< "$policy" \
          || fail "node $kind, thread $(basename "$task"), is not SCHED_FIFO ${prio[$kind]}: $policy"
      done
      k=$((k + 1))
    done
    echo "kill: every thread of the four nodes runs SCHED_FIFO (robot 80, controller 70, estimator 60, cameras 50)"
  else
    echo "kill: real-time scheduling not permitted here (chrt -f 1 true fails): the nodes run without --rt-priority"
  fi
  # Kill the controller while the arm moves (the servo takes ~3 s from the default start).
  for _ in $(seq 200); do
    sleep 0.05
    if grep '"type":"joint_state_t"' "$work/states.jsonl" 2>/dev/null | tail -n 1 | grep -q '"stopped":0'; then break; fi
  done
  sleep 0.5
  grep '"type":"joint_state_t"' "$work/states.jsonl" | tail -n 1 | grep -q '"stopped":0' || fail "the arm was not moving before the kill"
  kill_us=$(date +%s%6N)
  kill -9 "$controller"
  sleep 0.4
  for p in "${node_pids[@]}" "$echo_pid"; do kill -TERM "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  python3 - "$work/states.jsonl" "$kill_us" <<'PY'
import json, sys
kill = int(sys.argv[2])
lines = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
states = [m for m in lines if m.get("type") == "joint_state_t"]
commands = [m for m in lines if m.get("type") == "joint_command_t"]
after = [s for s in states if s["utime"] >= kill]
stop = next((s for s in after if s["stopped"] == 1 and not any(s["velocity_rad_s"])), None)
if stop is None:
    sys.exit(f"kill: the robot never stopped ({len(after)} states after the kill)")
moving = [s for s in after if s["utime"] > stop["utime"] and any(s["velocity_rad_s"])]
if moving:
    sys.exit("kill: the robot moved again after stopping")
# The watchdog's window, measured between the two messages' own stamps (the controller's last
# command, the robot's first stopped state), so that neither this script's nor the logger's
# scheduling enters it: not before the 100 ms watchdog, and within it plus a few robot periods
# (1 ms each) and the transit.
last = max((c for c in commands if c["utime"] <= stop["utime"]), key=lambda c: c["utime"], default=None)
if last is None:
    sys.exit("kill: no joint command before the stop")
dt_ms = (stop["utime"] - last["utime"]) / 1000
if not 99.0 <= dt_ms <= 105.0:
    sys.exit(f"kill: the robot stopped {dt_ms:.1f} ms after the controller's last command (window 99-105 ms: the 100 ms watchdog and a few robot periods)")
print(f"kill: robot stopped {dt_ms:.1f} ms after the controller's last command, {(stop['utime'] - kill) / 1000:.1f} ms after kill -9")
PY
fi
if [[ " $parts " == *" hostile "* ]]; then
  newns h
  # Datagrams at 6,000 a second from before the nodes start until they have converged: they start,
  # calibrate and servo under them.
  ip netns exec "$ns" python3 "$here/lcm_udp_fuzz.py" 239.255.76.67 7667 0 6000 7 > "$work/udp_fuzz.txt" 2>&1 &
  fuzz=$!; pids+=("$fuzz")
  sleep 0.3
  ip netns exec "$ns" "$asv" launch --lcm-url "$url" --config "$config" --until-converged --timeout 90 --json > "$work/hostile.json" \
    2> "$work/hostile.err" || fail "asv launch under hostile datagrams: $(cat "$work/hostile.json" "$work/hostile.err")"
  kill -0 "$fuzz" 2>/dev/null || fail "the UDP fuzzer stopped before the servo converged: $(cat "$work/udp_fuzz.txt")"
  kill -TERM "$fuzz"; wait "$fuzz" || true
  grep -q "\"converged\": true" "$work/hostile.json" || fail "hostile: $(cat "$work/hostile.json")"
  # Every node saw forged messages and counted them (they reached it: the transport passed them).
  for kind in robot cameras estimator controller; do
    line=$(grep "asv node $kind: {" "$work/hostile.err" || true)
    n=$(sed -n 's/.*"decode_errors":\([0-9]*\).*/\1/p' <<< "$line")
    [ -n "$n" ] && [ "$n" -gt 0 ] || fail "hostile: node $kind counted no decode error: ${line:-no counters}"
  done
  echo "hostile: $(cat "$work/udp_fuzz.txt"); launch $(tr -d "\n " < "$work/hostile.json")"
fi
if [[ " $parts " == *" tracking "* ]]; then
  newns t
  rm -f "$work/track.lcmlog"
  ip netns exec "$ns" lcm-logger --lcm-url="$url&recv_buf_size=8388608" --quiet "$work/track.lcmlog" &
  logger=$!; pids+=("$logger")
  sleep 0.3
  # The nodes run SCHED_FIFO where the machine allows it (as on a real rig): a loaded machine's
  # ordinary jobs (a build beside the suite) then cannot take the cameras node's frame rate.
  track_rt=()
  chrt -f 1 true 2>/dev/null && track_rt=(--realtime)
  ip netns exec "$ns" "$asv" launch --lcm-url "$url" --config "$config" --timeout 60 --json "${track_rt[@]}" > "$work/track_launch.json" \
    || fail "asv launch (moving target) exited $?: $(cat "$work/track_launch.json")"
  sleep 0.3
  kill -INT "$logger"; wait "$logger" || true
  "$asv" sim --config "$config" --out "$work/track_sim" --json > "$work/track_sim.json" || fail "asv sim (moving target) failed"
  # The comparison holds only if the cameras node kept its rate (at real-time priority it does
  # whatever else the machine runs; without, a loaded machine kept 46 of 90 frames): fewer than 60
  # of the window's 90 frames fail the test, naming the count.
  kept=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["tracking"]["frames"])' "$work/track_launch.json")
  [ "$kept" -ge 60 ] || fail "the cameras node kept $kept of the window's 90 frames over LCM (real-time: ${track_rt[*]:-not permitted}); LCM vs in-process not compared"
  python3 - "$work/track_launch.json" "$work/track_sim.json" <<'PY' || fail "tracking over LCM vs in-process"
import json, sys
lcm = json.load(open(sys.argv[1]))["tracking"]
sim = json.load(open(sys.argv[2]))["tracking"]
print(f"tracking: LCM {lcm['rms_translation_mm']:.3f} mm / {lcm['rms_rotation_deg']:.3f} deg over {lcm['frames']} frames, "
      f"in-process {sim['rms_translation_mm']:.3f} mm / {sim['rms_rotation_deg']:.3f} deg")
assert lcm["tracked"] and sim["tracked"], (lcm, sim)
assert lcm["frames"] > 50, lcm
for k in ("rms_translation_mm", "rms_rotation_deg"):
    r = lcm[k] / sim[k]
    assert 1 / 1.5 <= r <= 1.5, f"{k}: LCM / in-process = {r:.2f}"
PY
  "$asv" echo 'ASV_TARGET_STATE' --lcm-url "file://$work/track.lcmlog?speed=0" > "$work/track.jsonl"
  [ "$(grep -c '"type":"target_state_t"' "$work/track.jsonl")" -gt 100 ] || fail "too few target_state_t in the log"
  if grep -q '"error"' "$work/track.jsonl"; then fail "undecodable target_state_t in the log"; fi
  # Active cameras: the heads turned while tracking (their readings and the gaze commands are in
  # the log, and camera 1's pan moved by more than a degree).
  if grep -q "^camera[12]_joints:" "$config"; then
    "$asv" echo 'ASV_CAMERA_JOINT_.*' --lcm-url "file://$work/track.lcmlog?speed=0" > "$work/track_joints.jsonl"
    if grep -q '"error"' "$work/track_joints.jsonl"; then fail "undecodable camera-joint messages in the log"; fi
    python3 - "$work/track_joints.jsonl" <<'PY' || fail "camera joints over LCM (moving target)"
import json, sys
msgs = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
state = [m for m in msgs if m["channel"] == "ASV_CAMERA_JOINT_STATE"]
command = [m for m in msgs if m["channel"] == "ASV_CAMERA_JOINT_COMMAND"]
assert len(state) > 50 and len(command) > 50, (len(state), len(command))
pan1 = [s["position_rad"][0] for s in state]
print(f"camera joints: {len(state)} readings, {len(command)} commands; camera 1's pan {min(pan1) * 57.29578:.2f}..{max(pan1) * 57.29578:.2f} deg")
assert max(pan1) - min(pan1) > 1.0 / 57.29578, "camera 1's pan did not move"
PY
  fi
fi

# The namespaces must be gone once the test is (the trap does the same on failure and signals).
cleanup
trap - EXIT
if ip netns list | grep -q "asvt$$_"; then fail "namespaces left behind: $(ip netns list | grep "asvt$$_" | tr '\n' ' ')"; fi
echo "lcm_netns_test: ok ($parts)"
