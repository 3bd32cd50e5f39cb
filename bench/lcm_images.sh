#!/usr/bin/env bash
# LCM benchmark: raw camera frames (image_t, 1280x1024 GRAY8, 1.31 MB each, both cameras) at 60 Hz over
# udpm inside a network namespace: the robot and cameras nodes (--images) with the default scenario
# at camera_rate_hz 60, recorded by lcm-logger for 6 s; prints frames received / sent (seq span).
# Usage: bench/lcm_images.sh [BUILD_DIR]   (root: ip netns)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
asv="${1:-$root/build}/bin/asv"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
sed "s|\.\./|$root/config/|g; s/camera_rate_hz: 30/camera_rate_hz: 60/" "$root/config/scenario/default.yaml" > "$work/s60.yaml"
cat > "$work/run.sh" <<RUN
set -e
url='udpm://239.255.76.67:7667?ttl=0'
lcm-logger --lcm-url='udpm://239.255.76.67:7667?ttl=0&recv_buf_size=8388608' --quiet "$work/img.lcmlog" & L=\$!
"$asv" node robot --lcm-url "\$url" --config "$work/s60.yaml" 2>/dev/null & R=\$!
"$asv" node cameras --images --lcm-url "\$url" --config "$work/s60.yaml" 2>/dev/null & C=\$!
sleep 6
kill -TERM \$C \$R; wait \$C \$R 2>/dev/null || true
kill -INT \$L; wait \$L 2>/dev/null || true
RUN
"$root/scripts/run-in-netns.sh" bash "$work/run.sh" >/dev/null 2>&1
"$asv" echo 'ASV_IMAGE_C.' --lcm-url "file://$work/img.lcmlog?speed=0" > "$work/img.jsonl"
python3 - "$work/img.jsonl" <<'PY'
import json, sys
seqs, utimes = {1: [], 2: []}, []
for line in open(sys.argv[1]):
    m = json.loads(line)
    if "seq" in m:
        seqs[m["camera"]].append(m["seq"])
        utimes.append(m["utime"])
print("| camera | frames received / sent | lost | rate |\n|---|---|---|---|")
for c in (1, 2):
    s = seqs[c]
    span = s[-1] - s[0] + 1
    print(f"| {c} | {len(s)} / {span} | {100 * (1 - len(s) / span):.2f} % | {(len(s) - 1) / ((max(utimes) - min(utimes)) * 1e-6):.1f} Hz |")
PY
