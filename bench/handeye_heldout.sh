#!/usr/bin/env bash
# Held-out prediction (docs/calibration.md section 4): every method and asv noise model on 30 seeded
# synthetic sets of 8 and of 20 views, and on the three real recordings of data/visp (the Franka target
# poses found by asv poses first). Markdown on stdout.
# Usage: bench/handeye_heldout.sh [BUILD_DIR]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
data="$root/data/visp"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
eih="$data/visp-3.7-franka-eye-in-hand" eth="$data/visp-3.7-franka-eye-to-hand"
"$build/bin/asv" poses --images "$eih/franka_image-%d.png" --camera "$eih/franka_camera.xml" --target chessboard:9x6:0.0236 \
  --output-dir "$work/eih" --json > /dev/null
"$build/bin/asv" poses --images "$eth/franka_image-%d.png" --camera "$eth/franka_camera_visp.xml" --target apriltag:36h11:0.048 \
  --output-dir "$work/eth" --json > /dev/null
OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 "$build/bin/asv_bench_handeye_heldout" --sets 30 --views 8,20 \
  --recording "Panda (ViSP 3.5)" "$data/visp-3.5-panda-poses/pose_fPe_%d.yaml" "$data/visp-3.5-panda-poses/pose_cPo_%d.yaml" in-hand \
  --recording "Franka eye-in-hand" "$eih/franka_pose_rPe_%d.yaml" "$work/eih/pose_cPo_%d.yaml" in-hand \
  --recording "Franka eye-to-hand" "$eth/franka_pose_rPe_%d.yaml" "$work/eth/pose_cPo_%d.yaml" to-hand
