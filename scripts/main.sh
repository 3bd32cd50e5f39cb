#!/usr/bin/env bash
# The main job: set-up, incremental build, then the default run writing reports into out/.
# Until the servo simulator lands this is the paper's section 5: the reconstruction with the true
# rig (out/paper-truth/report.md) and the whole reproduction with plots (out/paper/index.md).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${ASV_BUILD_DIR:-$root/build}"
out="${1:-$root/out}"
"$root/scripts/build.sh"
export LCM_DEFAULT_URL=memq://
cd "$root"
"$build/bin/asv" paper reconstruct --truth --out "$out/paper-truth"
"$build/bin/asv" paper sensitivity --out "$out/paper"
echo "reports: $out/paper-truth/report.md, $out/paper/index.md"
