#!/usr/bin/env bash
# The long run of issue 16: the four nodes split over two hosts (network namespaces joined by a
# veth pair; robot and controller on A, cameras and estimator on B, B's clock 250 ms ahead), 5 % of
# the datagrams lost both ways, the circle scenario's target moving for the whole run. Reports every
# node's resident memory, threads and file descriptors after warm-up and at the end, the crashes, the
# capture -> command latency p50/p99/max (the controller's pose_age_us at the first command on each
# new target state) and the tracking figures. The test suite runs the same for 60 s
# (LcmTwoHosts.SixtySecondSoakOfAMovingTargetIsFlat).
# Usage: bench/lcm_two_hosts.sh [BUILD_DIR] [SECONDS]   (default 600 s; root: ip netns, nftables)
# Environment: SOAK_CLOCK_OFFSET_MS (default 250), host B's clock offset.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
secs="${2:-600}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
bash "$root/tests/integration/lcm_two_hosts_test.sh" "$build/bin/asv" "$root/config/scenario/circle.yaml" "$work" "soak=$secs" \
  > "$work/out.txt" || { cat "$work/out.txt" >&2; exit 1; }
sed -n 's/^soak: //p' "$work/out.txt" > "$work/soak.json"
python3 - "$work/soak.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
print(f"### {r['seconds']:.0f} s over two hosts, 5 % loss both ways (warm-up {r['warm_up_s']:.0f} s)\n")
print("| node | RSS after warm-up (KiB) | RSS at the end (KiB) | growth (KiB) | largest (KiB) | threads, first -> last third | file descriptors | CPU (cores), first -> last third |")
print("|---|---|---|---|---|---|---|---|")
for k, n in r["nodes"].items():
    print(f"| {k} | {n['rss_kib_warm']} | {n['rss_kib_end']} | {n['rss_growth_kib']} | {n['rss_kib_max']} | {n['threads'][0]} -> {n['threads'][1]} | "
          f"{n['fds'][0]} -> {n['fds'][1]} | {n['cpu_share'][0]} -> {n['cpu_share'][1]} |")
print("\n| window from (s) | new target states | PREDICTING statuses | capture -> command p50 (ms) | max (ms) |")
print("|---|---|---|---|---|")
for w in r["per_window"]:
    print(f"| {w['from_s']} | {w['new_states']} | {w['predicting']} | {w['p50_ms']} | {w['max_ms']} |")
l, t = r["latency_ms"], r["tracking"]
print(f"\ncrashes {r['crashes']}; capture -> command latency p50 {l['p50']} ms, p99 {l['p99']} ms, max {l['max']} ms over {l['samples']} "
      f"target states; lost poses {r['lost_poses']}; controller states {r['states']}")
print(f"\ntracking from {t['from_s']:.0f} s: TRUE RMS {t['rms_translation_mm']:.2f} mm / {t['rms_rotation_deg']:.3f} deg, "
      f"max {t['max_translation_mm']:.2f} mm, lost steps {t['lost_steps']}, tracked: {t['tracked']}")
PY
