#!/usr/bin/env bash
# The whole test suite: set-up, incremental build, then every test under ctest.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${ASV_BUILD_DIR:-$root/build}"
"$root/scripts/build.sh"
export LCM_DEFAULT_URL=memq://   # never multicast on the host's interfaces
cd "$build"
ctest --output-on-failure -j "$(nproc)" --timeout 600
