#!/usr/bin/env bash
# The servo loop split over two "hosts": two network namespaces joined by a veth pair (host A
# 192.0.2.1/24, host B 192.0.2.2/24, addresses that exist only inside them), multicast routed over
# the veth, udpm with ttl=1. Robot and controller run on A, cameras and estimator on B. Faults are
# injected with nftables inside the namespaces (the kernel has no sch_netem). Multicast never leaves
# the two namespaces: they have no other interface than lo and the veth, checked. Everything is
# removed by a trap.
#
# Parts (default: all but soak):
#   split      asv launch --nodes robot,controller on A, --nodes cameras,estimator on B: converges
#   loss       1 %, 5 %, 20 % of the datagrams dropped B->A, and both ways: converges (1, 5 %), or
#              converges or holds still (20 %); no command moves the arm on a pose older than two
#              camera periods; servo_status_t counts the lost poses
#   partition  all traffic A<->B dropped for 0.3 s and for 3 s while servoing: the arm on A stands
#              still within 100 ms; every node keeps running; servoing resumes and converges. Then
#              the controller on B (the robot alone on A): the robot's watchdog stops it within
#              100 ms (+ a robot period) of the partition
#   restart    the estimator killed (-9) and restarted mid-run; then the cameras: converges
#   clock      host B's clock 250 ms ahead, then 250 ms behind (asv node --clock-offset-ms): converges;
#              a camera frozen for 200 ms (SIGSTOP) still gives STALE_POSE
#   soak=S     S seconds (default 60) of CONFIG's moving target (use a moving scenario) over the
#              split with 5 % loss both ways: resident memory, file descriptors and threads of every
#              node after warm-up and at the end, 0 crashes, capture -> command latency p50/p99/max
#              (the controller's pose_age_us), the tracking figures
# Usage: lcm_two_hosts_test.sh ASV_EXE CONFIG WORKDIR [part...]
# Prints one line of figures per run; exits non-zero naming what failed.
set -euo pipefail
asv="$1"; config="$2"; work="$3"; shift 3
parts="${*:-split loss partition restart clock}"
mkdir -p "$work"
url='udpm://239.255.76.67:7667?ttl=1'
# shellcheck source=netns_common.sh
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/netns_common.sh"
command -v ip >/dev/null || fail "iproute2 missing"
command -v nft >/dev/null || fail "nftables missing (scripts/install-deps.sh installs it)"
[ "$(id -u)" -eq 0 ] || fail "needs root for ip netns"
now_us() { date +%s%6N; }

# Two hosts: $A and $B (namespace names), fresh for every run.
run_no=0
hosts() {
  run_no=$((run_no + 1))
  A="asvh$$_${run_no}a"; B="asvh$$_${run_no}b"
  ip netns add "$A"; namespaces+=("$A")
  ip netns add "$B"; namespaces+=("$B")
  ip link add va netns "$A" type veth peer name vb netns "$B"
  local ns dev addr
  for pair in "$A va 192.0.2.1" "$B vb 192.0.2.2"; do
    read -r ns dev addr <<< "$pair"
    ip -n "$ns" link set lo up
    ip -n "$ns" addr add "$addr/24" dev "$dev"
    ip -n "$ns" link set "$dev" up multicast on
    ip -n "$ns" route add 224.0.0.0/4 dev "$dev"
    ip netns exec "$ns" sysctl -q -w net.core.rmem_max=8388608 >/dev/null 2>&1 || true
    # The only interfaces: multicast cannot leave the pair.
    local links
    links=$(ip -n "$ns" -o link show | awk -F': ' '{print $2}' | sed 's/@.*//' | sort | tr '\n' ' ')
    [ "$links" = "lo $dev " ] || fail "namespace $ns has interfaces '$links', expected only lo and $dev"
    ip netns exec "$ns" nft add table inet asvfault
    ip netns exec "$ns" nft "add chain inet asvfault input { type filter hook input priority 0; }"
  done
}
# Drops PERCENT % of the datagrams host $1 receives from the other host (its input chain, by source
# address: the host's own multicast, looped back locally, is never dropped).
lose() {
  local ns="$1" pct="$2" from
  from=$([ "$ns" = "$A" ] && echo 192.0.2.2 || echo 192.0.2.1)
  ip netns exec "$ns" nft add rule inet asvfault input ip saddr "$from" udp dport 7667 numgen random mod 100 '<' "$pct" counter drop
}
# Sets t0 to the instant from which nothing of B's reaches A (A's rule in place; B's follows).
partition() {
  ip netns exec "$A" nft add rule inet asvfault input ip saddr 192.0.2.2 drop comment '"partition"'
  t0=$(now_us)
  ip netns exec "$B" nft add rule inet asvfault input ip saddr 192.0.2.1 drop comment '"partition"'
}
heal() {
  local ns h
  for ns in "$A" "$B"; do
    for h in $(ip netns exec "$ns" nft -a list chain inet asvfault input | sed -n 's/.*"partition".*# handle \([0-9]*\)/\1/p'); do
      ip netns exec "$ns" nft delete rule inet asvfault input handle "$h"
    done
  done
}
# Counters of the host's nftables rules (what was dropped).
dropped() { ip netns exec "$1" nft list chain inet asvfault input | awk '{for (i = 1; i < NF; ++i) if ($i == "packets") n += $(i + 1)} END {print n + 0}'; }

# node HOST KIND [args...]: starts `asv node KIND` in HOST; its pid in $node_pid, stderr in $work/$run.KIND.err
declare -A node_pid_of
node() {
  local ns="$1" kind="$2"; shift 2
  local extra=()
  if [ "$kind" = estimator ] || [ "$kind" = controller ]; then extra=(--rig "$work/rig.yaml"); fi
  ip netns exec "$ns" "$asv" node "$kind" --lcm-url "$url" --config "$config" "${extra[@]}" "$@" \
    2> "$work/$run.$kind.err" &
  node_pid_of[$kind]=$!
  pids+=("$!")
}
# Status and joint streams as host A sees them, one JSON line a message.
record_a() {
  ip netns exec "$A" "$asv" echo "$1" --lcm-url "$url" > "$work/$run.a.jsonl" &
  echo_pid=$!; pids+=("$echo_pid")
}
iterations() { grep '"servo_status_t"' "$work/$run.a.jsonl" 2>/dev/null | tail -n 1 | sed -n 's/.*"iterations":\([0-9]*\).*/\1/p'; }
wait_iterations() {  # until the controller has made $1 steps (the arm moving), at most 60 s
  for _ in $(seq 600); do [ "$(iterations || echo 0)" -ge "$1" ] 2>/dev/null && return 0; sleep 0.1; done
  fail "$run: the controller did not reach $1 iterations in 60 s"
}
wait_converged() {  # at most $1 s
  for _ in $(seq $(($1 * 10))); do grep -q '"converged":1' "$work/$run.a.jsonl" 2>/dev/null && return 0; sleep 0.1; done
  return 1
}
all_alive() { for k in "${!node_pid_of[@]}"; do kill -0 "${node_pid_of[$k]}" 2>/dev/null || fail "$run: node $k died: $(tail -n 3 "$work/$run.$k.err")"; done; }
# Stops the run's nodes (SIGTERM: each prints its counters and must exit 0).
stop_nodes() {
  all_alive
  for k in "${!node_pid_of[@]}"; do kill -TERM "${node_pid_of[$k]}" 2>/dev/null || true; done
  for k in "${!node_pid_of[@]}"; do wait "${node_pid_of[$k]}" || fail "$run: node $k exited $? on SIGTERM: $(tail -n 3 "$work/$run.$k.err")"; done
  kill -TERM "$echo_pid" 2>/dev/null || true; wait "$echo_pid" 2>/dev/null || true
  node_pid_of=()
}
# The four nodes of the split (robot, controller on A; cameras, estimator on B); $1: B's extra args.
split_nodes() {
  local b_args=("$@")
  node "$A" robot
  node "$A" controller
  node "$B" cameras "${b_args[@]}"
  node "$B" estimator "${b_args[@]}"
  wait_ready "$work/$run".{robot,controller,cameras,estimator}.err
}
# Python checks on the run's record: analyse.py RUN-FILE MODE ARGS...
analyse() {
  python3 - "$@" <<'PY'
import json, sys
path, mode = sys.argv[1], sys.argv[2]
msgs = [json.loads(l) for l in open(path) if l.strip()]
status = [m for m in msgs if m.get("type") == "servo_status_t"]
states = [m for m in msgs if m.get("type") == "joint_state_t"]
period_us = float(sys.argv[3])
if not status:
    sys.exit(f"{mode}: no servo_status_t reached host A")
moving = [s for s in status if any(abs(v) > 0 for v in s["camera_velocity"])]
# Never a command on stale data: every command that moves the arm used a pose at most two camera
# periods old (the controller's own judgement, pose_age_us, on its clock only).
bad = [s for s in moving if not (0 <= s["pose_age_us"] <= 2 * period_us)]
if bad:
    sys.exit(f"{mode}: {len(bad)} commands moved the arm on a pose older than two periods, first {bad[0]}")
last = status[-1]
out = {"statuses": len(status), "iterations": last["iterations"],
       "lost_poses": last["lost_poses"], "lost_joint_states": last["lost_joint_states"], "stale_poses": last["stale_poses"],
       "stale_state_steps": sum(s["state"] == "STALE_POSE" for s in status)}
ages = sorted(s["pose_age_us"] for s in status if s["pose_age_us"] >= 0 and s["state"] != "STALE_POSE")
if ages:
    out["pose_age_ms_p50"] = round(ages[len(ages) // 2] / 1000, 2)
    out["pose_age_ms_max"] = round(ages[-1] / 1000, 2)
if mode == "partition":
    t0, t1, limit_ms, by = int(sys.argv[4]), int(sys.argv[5]), float(sys.argv[6]), sys.argv[7]
    # The arm on A: the first joint state after the partition began in which it stands still
    # (zero velocity; with `by` == watchdog, also stopped = 1), and it stays still until the link is back.
    after = [s for s in states if t0 <= s["utime"] <= t1]
    still = lambda s: not any(s["velocity_rad_s"]) and (by != "watchdog" or s["stopped"] == 1)
    stop = next((s for s in after if still(s)), None)
    if stop is None:
        sys.exit(f"partition: the arm never stood still during the {(t1 - t0) / 1e3:.0f} ms partition ({len(after)} states)")
    moved = [s for s in after if s["utime"] > stop["utime"] and not still(s)]
    if moved:
        sys.exit(f"partition: the arm moved again during the partition, {len(moved)} states")
    out["stood_still_ms"] = round((stop["utime"] - t0) / 1000, 1)
    if out["stood_still_ms"] > limit_ms:
        sys.exit(f"partition: the arm stood still {out['stood_still_ms']} ms after the partition began (limit {limit_ms} ms)")
    # Resumed: the first command after the link came back that moves the arm on a pose.
    resumed = [s for s in status if s["utime"] > t1 and s["pose_age_us"] >= 0 and any(s["camera_velocity"])]
    out["resumed_after_ms"] = round((resumed[0]["utime"] - t1) / 1000, 1) if resumed else None
if mode == "freeze":
    t0, t1 = int(sys.argv[4]), int(sys.argv[5])
    during = [s for s in status if t0 <= s["utime"] <= t1 + 150000]
    out["stale_pose_during_freeze"] = sum(s["state"] == "STALE_POSE" for s in during)
    if out["stale_pose_during_freeze"] == 0:
        sys.exit(f"freeze: no STALE_POSE while the cameras were frozen ({[s['state'] for s in during]})")
print(json.dumps(out))
PY
}

period_us=$(python3 -c 'import re,sys; t=open(sys.argv[1]).read(); m=re.search(r"^camera_rate_hz:\s*([0-9.]+)", t, re.M); print(1e6/float(m.group(1)) if m else 1e6/30)' "$config")
# The calibrated rig once, for every estimator and controller (a node would otherwise calibrate at
# each start).
"$asv" calibrate-sim --config "$config" --output-rig "$work/rig.yaml" > /dev/null || fail "asv calibrate-sim"

if [[ " $parts " == *" split "* ]]; then
  hosts; run=split
  # The documented recipe: one asv launch per host, each starting its share.
  ip netns exec "$B" "$asv" launch --lcm-url "$url" --config "$config" --nodes cameras,estimator > "$work/split.b.txt" 2>&1 &
  b=$!; pids+=("$b")
  ip netns exec "$A" "$asv" launch --lcm-url "$url" --config "$config" --nodes robot,controller --until-converged --timeout 90 --json \
    > "$work/split.a.json" 2> "$work/split.a.err" || fail "split: host A's launch: $(cat "$work/split.a.json" "$work/split.a.err")"
  kill -0 "$b" 2>/dev/null || fail "split: host B's launch ended: $(cat "$work/split.b.txt")"
  kill -TERM "$b"; wait "$b" || fail "split: host B's launch exited $? on SIGTERM: $(cat "$work/split.b.txt")"
  grep -q '"converged": true' "$work/split.a.json" || fail "split: $(cat "$work/split.a.json")"
  echo "split: converged over the veth, A: robot+controller, B: cameras+estimator: $(tr -d '\n ' < "$work/split.a.json")"
fi

if [[ " $parts " == *" loss "* ]]; then
  for case in "1 one" "5 one" "20 one" "1 both" "5 both" "20 both"; do
    read -r pct dir <<< "$case"
    hosts; run="loss${pct}_$dir"
    lose "$A" "$pct"
    [ "$dir" = both ] && lose "$B" "$pct"
    record_a ASV_SERVO_STATUS
    split_nodes
    t_start=$(now_us)
    converged=yes
    wait_converged 60 || converged=no
    sleep 0.3
    stop_nodes
    figures=$(analyse "$work/$run.a.jsonl" loss "$period_us") || fail "$run: $figures"
    drop="A $(dropped "$A")"
    if [ "$dir" = both ]; then drop="$drop, B $(dropped "$B")"; fi
    echo "$run: $pct % lost $([ "$dir" = both ] && echo "both ways" || echo "B->A"), converged: $converged in $(( ($(now_us) - t_start) / 1000 )) ms; datagrams dropped: $drop; $figures"
    if [ "$converged" = no ]; then
      # 20 %: holding still is allowed; 1 % and 5 % must converge.
      [ "$pct" = 20 ] || fail "$run: did not converge in 60 s"
    fi
    # The count must be honest at every level: never more lost poses than datagrams dropped into A.
    # It must be seen at 20 %: with ~80 poses a run, none lost there has odds of 0.8^80 ~ 2e-8, while
    # at 5 % (0.95^80 ~ 2 %) a run without a lost pose is chance, not a bug (CI saw one), so no
    # lower bound is asserted below 20 %.
    python3 -c 'import json,sys
f = json.loads(sys.argv[1]); pct, dropped = int(sys.argv[2]), int(sys.argv[3])
if f["lost_poses"] > dropped: sys.exit("%d lost poses counted but only %d datagrams dropped" % (f["lost_poses"], dropped))
if pct >= 20 and f["lost_poses"] == 0: sys.exit("no lost pose counted")' "$figures" "$pct" "$(dropped "$A")" \
      || fail "$run: servo_status_t lost-pose count wrong at $pct % loss"
  done
fi

# partition_run SECS LIMIT_MS BY: with the run's nodes servoing, cuts the link for SECS, heals it,
# waits for convergence, stops the nodes and checks the arm stood still within LIMIT_MS (BY: command
# or watchdog); the figures in $figures.
partition_run() {
  wait_iterations 15
  partition
  sleep "$1"
  all_alive
  t1=$(now_us); heal
  wait_converged 60 || fail "$run: no convergence after the link came back"
  stop_nodes
  figures=$(analyse "$work/$run.a.jsonl" partition "$period_us" "$t0" "$t1" "$2" "$3") || fail "$run: $figures"
}

if [[ " $parts " == *" partition "* ]]; then
  for secs in 0.3 3; do
    hosts; run="partition_${secs}s"
    record_a 'ASV_SERVO_STATUS|ASV_JOINT_STATE'
    split_nodes
    # The controller on A holds the arm two camera periods after the last pose; limit 100 ms.
    partition_run "$secs" 100 command
    echo "$run: every node kept running, servoing resumed and converged; $figures"
  done
  # The controller across the link from the robot: the robot's watchdog stops the arm.
  hosts; run=partition_watchdog
  record_a 'ASV_SERVO_STATUS|ASV_JOINT_STATE'
  node "$A" robot
  node "$B" controller
  node "$B" cameras
  node "$B" estimator
  wait_ready "$work/$run".{robot,controller,cameras,estimator}.err
  # Its last command arrived before the partition: stopped (watchdog) within 100 ms + a robot period.
  partition_run 0.5 101 watchdog
  echo "$run: controller on B, robot alone on A: the watchdog stopped the arm; $figures"
fi

if [[ " $parts " == *" restart "* ]]; then
  for victim in estimator cameras; do
    hosts; run="restart_$victim"
    record_a ASV_SERVO_STATUS
    split_nodes
    wait_iterations 15
    kill -9 "${node_pid_of[$victim]}"; wait "${node_pid_of[$victim]}" 2>/dev/null || true
    sleep 0.3
    node "$B" "$victim"
    wait_ready "$work/$run.$victim.err"
    wait_converged 60 || fail "$run: no convergence after the $victim restarted"
    stop_nodes
    figures=$(analyse "$work/$run.a.jsonl" restart "$period_us") || fail "$run: $figures"
    echo "$run: kill -9 of the $victim at 15 iterations, restarted: its stream followed, converged; $figures"
  done
fi

if [[ " $parts " == *" clock "* ]]; then
  for offset in 250 -250; do
    hosts; run="clock_${offset}ms"
    record_a ASV_SERVO_STATUS
    split_nodes --clock-offset-ms "$offset"
    wait_iterations 15
    # A camera frozen for 200 ms: its stamps, on a clock 250 ms ahead, would look fresh to a
    # comparison of clocks; the latency says how old they are.
    t0=$(now_us)
    kill -STOP "${node_pid_of[cameras]}"; sleep 0.2; kill -CONT "${node_pid_of[cameras]}"
    t1=$(now_us)
    wait_converged 60 || fail "$run: no convergence with host B's clock $offset ms off"
    stop_nodes
    figures=$(analyse "$work/$run.a.jsonl" freeze "$period_us" "$t0" "$t1") || fail "$run: $figures"
    echo "$run: host B's clock $offset ms off: converged; cameras frozen 200 ms gave STALE_POSE; $figures"
  done
fi

for p in $parts; do
  [[ "$p" == soak* ]] || continue
  secs="${p#soak}"; secs="${secs#=}"; secs="${secs:-60}"
  hosts; run=soak
  lose "$A" 5; lose "$B" 5
  record_a ASV_SERVO_STATUS
  # B: the cameras and the estimator, on a clock ${SOAK_CLOCK_OFFSET_MS:-250} ms off A's.
  node "$B" cameras --clock-offset-ms "${SOAK_CLOCK_OFFSET_MS:-250}"
  node "$B" estimator --clock-offset-ms "${SOAK_CLOCK_OFFSET_MS:-250}"
  wait_ready "$work/soak".{cameras,estimator}.err
  # A: asv launch starts the robot and the controller and scores the tracking from the truth
  # channel (timed by its reception on A) over the run.
  ip netns exec "$A" "$asv" launch --lcm-url "$url" --config "$config" --nodes robot,controller --duration "$secs" --json \
    > "$work/soak.launch.json" 2> "$work/soak.launch.err" &
  launch=$!; pids+=("$launch")
  for _ in $(seq 600); do
    for p in $(ip netns pids "$A"); do
      cmd=$(tr '\0' ' ' < "/proc/$p/cmdline" 2>/dev/null || true)
      [[ "$cmd" == *" node robot "* ]] && node_pid_of[robot]=$p
      [[ "$cmd" == *" node controller "* ]] && node_pid_of[controller]=$p
    done
    [ -n "${node_pid_of[robot]:-}" ] && [ -n "${node_pid_of[controller]:-}" ] && break
    sleep 0.1
  done
  [ -n "${node_pid_of[controller]:-}" ] || fail "soak: host A's launch started no controller: $(cat "$work/soak.launch.err")"
  # Every node's resident memory, threads and descriptors, every 2 s, until A's launch ends.
  : > "$work/soak.resources"
  while kill -0 "$launch" 2>/dev/null; do
    for k in robot controller cameras estimator; do
      pid=${node_pid_of[$k]}
      # A node of A's that has just ended with the launch is not sampled; one that died is caught below.
      # It may end between any two of these reads (seen: /proc/PID/stat gone after its status was
      # read), or be a zombie without VmRSS: then the sample is skipped, not the test failed.
      # CPU time so far (user, system; clock ticks): fields 14 and 15 of /proc/PID/stat.
      { rss=$(awk '/^VmRSS/ {print $2}' "/proc/$pid/status") && thr=$(awk '/^Threads/ {print $2}' "/proc/$pid/status") &&
        fds=$(ls "/proc/$pid/fd" | wc -l) && cpu=$(sed 's/.*) //' "/proc/$pid/stat" | awk '{print $12, $13}'); } 2> /dev/null || continue
      [ -n "$rss" ] && [ -n "$thr" ] && [ -n "$cpu" ] || continue
      echo "$(now_us) $k $rss $thr $fds $cpu" >> "$work/soak.resources"
    done
    sleep 2
  done
  rc=0; wait "$launch" || rc=$?
  # 0: tracked; 3: ran, not tracked (reported, failed below); 1: a node died or the run timed out.
  [ "$rc" = 0 ] || [ "$rc" = 3 ] || fail "soak: host A's launch exited $rc: $(cat "$work/soak.launch.json" "$work/soak.launch.err")"
  grep -q "node .* exited" "$work/soak.launch.json" && fail "soak: $(cat "$work/soak.launch.json")"
  unset 'node_pid_of[robot]' 'node_pid_of[controller]'
  stop_nodes
  tol_mm=$(python3 -c 'import re,sys; m=re.search(r"^tracking_tolerance_mm:\s*([0-9.]+)", open(sys.argv[1]).read(), re.M); print(m.group(1) if m else 5.0)' "$config")
  python3 - "$work/soak.resources" "$work/soak.a.jsonl" "$secs" "$work/soak.launch.json" "$tol_mm" <<'PY' || fail "soak"
import json, sys
rows = [l.split() for l in open(sys.argv[1]) if l.strip()]
secs = float(sys.argv[3])
t_first = int(rows[0][0])
warm_s = min(20.0, secs / 3)  # after start-up and the first servo
out = {"seconds": secs, "warm_up_s": warm_s, "nodes": {}}
for kind in ("robot", "controller", "cameras", "estimator"):
    r = [(int(t), int(rss), int(thr), int(fds), int(ut) + int(st)) for t, k, rss, thr, fds, ut, st in rows if k == kind]
    after = [x for x in r if (x[0] - t_first) / 1e6 >= warm_s]
    warm, end = after[0], after[-1]
    first, last = after[: max(1, len(after) // 3)], after[-max(1, len(after) // 3):]
    # CPU share (of one core) over the first and the last third after warm-up.
    share = lambda xs: round((xs[-1][4] - xs[0][4]) / 100 / max(1e-9, (xs[-1][0] - xs[0][0]) / 1e6), 3) if len(xs) > 1 else None
    # Flat: a few MiB of allocator noise at most; threads and descriptors never more at the end
    # than at the start. (Camera 2 renders on a persistent thread, sim/worker.h: a thread made
    # per frame came and went between samples and failed this check by chance.)
    growth_kib = end[1] - warm[1]
    out["nodes"][kind] = {"rss_kib_warm": warm[1], "rss_kib_end": end[1], "rss_growth_kib": growth_kib, "rss_kib_max": max(x[1] for x in r),
                          "threads": [max(x[2] for x in first), max(x[2] for x in last)], "fds": [max(x[3] for x in first), max(x[3] for x in last)],
                          "cpu_share": [share(first), share(last)]}
    n = out["nodes"][kind]
    assert growth_kib <= 4096, f"{kind}: resident memory grew {growth_kib} KiB after warm-up"
    assert n["threads"][1] <= n["threads"][0], f"{kind}: threads {n['threads']}"
    assert n["fds"][1] <= n["fds"][0], f"{kind}: file descriptors {n['fds']}"
status = [json.loads(l) for l in open(sys.argv[2]) if l.strip()]
status = [s for s in status if s.get("type") == "servo_status_t"]
# Capture -> command: the controller's age of the state at the first command that used it.
ages, last = [], None
for s in status:
    if s["pose_utime"] != last and s["pose_age_us"] >= 0:
        ages.append(s["pose_age_us"] / 1000)
    last = s["pose_utime"]
# The same per minute (per 10 s in a run under two minutes): is anything drifting?
window = 60 if secs >= 120 else 10
t0 = status[0]["utime"]
out["per_window"] = []
for w in range(int(secs // window) + 1):
    ws = [s for s in status if w * window <= (s["utime"] - t0) / 1e6 < (w + 1) * window]
    if not ws:
        continue
    wa, prev = [], None
    for s in ws:
        if s["pose_utime"] != prev and s["pose_age_us"] >= 0:
            wa.append(s["pose_age_us"] / 1000)
        prev = s["pose_utime"]
    wa.sort()
    out["per_window"].append({"from_s": w * window, "new_states": len(wa), "predicting": sum(s["state"] == "PREDICTING" for s in ws),
                              "p50_ms": round(wa[len(wa) // 2], 1) if wa else None, "max_ms": round(wa[-1], 1) if wa else None})
ages.sort()
# The soak must have exercised the loop: at least 3 new states a second. (The rate itself is the
# machine's: 16 a second on a quiet 2-core machine, 9 in one CI run under load; bench/lcm_two_hosts.sh
# measures it.)
assert len(ages) > 3 * secs, f"only {len(ages)} new states reached the controller in {secs} s"
q = lambda p: round(ages[min(len(ages) - 1, int(p * len(ages)))], 2)
out["latency_ms"] = {"p50": q(0.5), "p99": q(0.99), "max": round(ages[-1], 2), "samples": len(ages)}
last = status[-1]
out["lost_poses"] = last["lost_poses"]
out["lost_joint_states"] = last["lost_joint_states"]
out["states"] = {k: sum(s["state"] == k for s in status) for k in sorted({s["state"] for s in status})}
out["crashes"] = 0
launch = json.load(open(sys.argv[4]))
out["tracking"] = launch["tracking"]
print("soak: " + json.dumps(out))
assert launch["tracking"]["tracked"], f"the moving target was not tracked: {json.dumps(launch['tracking'])}"
# The TRUE error over the whole soak (from the truth channel, after the settling time): within the
# scenario's tracking tolerance at every frame. Measured on a quiet 2-core machine: 1.08 mm RMS,
# 2.07 mm at worst over 60 s (in-process, the same scenario: 1.1 mm RMS).
tol_mm = float(sys.argv[5])
assert launch["tracking"]["max_translation_mm"] <= tol_mm, f"TRUE error up to {launch['tracking']['max_translation_mm']:.2f} mm (limit {tol_mm} mm)"
PY
done

# The namespaces must be gone once the test is (the trap does the same on failure and signals).
cleanup
trap - EXIT
if ip netns list | grep -q "asvh$$_"; then fail "namespaces left behind: $(ip netns list | grep "asvh$$_" | tr '\n' ' ')"; fi
echo "lcm_two_hosts_test: ok ($parts)"
