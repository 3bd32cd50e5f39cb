#!/usr/bin/env bash
# The main job: set-up, incremental build, then the dual-camera PBVS simulation with the default
# scenario (out/sim/report.md), followed by the paper's section 5 reproduction (out/paper/index.md)
# and the true-rig reconstruction (out/paper-truth/report.md).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${ASV_BUILD_DIR:-$root/build}"
out="${1:-$root/out}"
"$root/scripts/build.sh"
export LCM_DEFAULT_URL=memq://
cd "$root"
"$build/bin/asv" sim --config config/scenario/default.yaml --out "$out/sim"
"$build/bin/asv" paper sensitivity --out "$out/paper"
"$build/bin/asv" paper reconstruct --truth --out "$out/paper-truth"
echo "reports: $out/sim/report.md, $out/paper/index.md, $out/paper-truth/report.md"
