#!/usr/bin/env bash
# The main job: set-up, incremental build, then the default run writing a report into out/.
# Until the servo simulator lands this is the paper's section 5 reconstruction with the true rig.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${ASV_BUILD_DIR:-$root/build}"
out="${1:-$root/out/paper-truth}"
"$root/scripts/build.sh"
export LCM_DEFAULT_URL=memq://
cd "$root"
"$build/bin/asv" paper reconstruct --truth --out "$out"
echo "report: $out/report.md"
