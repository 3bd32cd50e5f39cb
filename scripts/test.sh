#!/usr/bin/env bash
# The whole test suite: set-up, incremental build, every test under ctest, then the sanitizer
# build of the unit tests and the fuzzers (scripts/sanitize-and-fuzz.sh).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${ASV_BUILD_DIR:-$root/build}"
"$root/scripts/build.sh"
export LCM_DEFAULT_URL=memq://   # never multicast on the host's interfaces
cd "$build"
ctest --output-on-failure -j "$(nproc)" --timeout 600
# Then the unit tests under ASan + UBSan (clang) and the fuzzers, for a bounded time each.
"$root/scripts/sanitize-and-fuzz.sh"
