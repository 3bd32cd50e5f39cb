#!/usr/bin/env bash
# Hand-eye at scale (docs/calibration.md section 6): the solve at 100, 1,000, 10,000 and 50,000 views,
# asv beside ViSP and OpenCV (asv_bench_handeye_scale: one child process per method and size, peak
# memory of each), then `asv handeye --json` end to end on 5,000 and 50,000 synthetic views written
# as ViSP pose files (time and peak resident memory by /usr/bin/time). Markdown on stdout.
# Usage: bench/handeye_scale.sh [BUILD_DIR]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 "$build/bin/asv_bench_handeye_scale" --views 100,1000,10000,50000 --budget-s 60
echo
echo "\`asv handeye --json\` on ViSP pose files (parsing included), /usr/bin/time:"
echo
echo "| views | pose files | wall time (s) | peak memory (MB) | pairs used |"
echo "|---|---|---|---|---|"
for n in 5000 50000; do
  mkdir -p "$work/$n"
  "$build/bin/asv_bench_handeye_scale" --write-poses "$work/$n" --views "$n" > /dev/null
  /usr/bin/time -f "%e %M" -o "$work/time" "$build/bin/asv" handeye --rMe "$work/$n/pose_fPe_%d.yaml" --cMo "$work/$n/pose_cPo_%d.yaml" \
    --json > "$work/out.json"
  read -r wall kb < "$work/time"
  pairs=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["pairs_used"])' "$work/out.json")
  echo "| $n | $((2 * n)) | $wall | $((kb / 1024)) | $pairs |"
  rm -rf "${work:?}/$n"
done
