#!/usr/bin/env bash
# The whole test suite: set-up, incremental build, every test under ctest, then the sanitizer
# build of the unit tests and the fuzzers (scripts/sanitize-and-fuzz.sh).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${ASV_BUILD_DIR:-$root/build}"
# Each stage's wall time is printed at the end (where the suite's time goes).
stage() { local name="$1"; shift; local t0=$SECONDS; "$@"; times+=("$name $((SECONDS - t0)) s"); }
times=()
stage "build" "$root/scripts/build.sh"
export LCM_DEFAULT_URL=memq://   # never multicast on the host's interfaces
cd "$build"
stage "ctest" ctest --output-on-failure -j "$(nproc)" --timeout 600
# Then the unit tests under ASan + UBSan (clang) and the fuzzers, for a bounded time each.
stage "sanitizers and fuzzers" "$root/scripts/sanitize-and-fuzz.sh"
echo "== stage times: ${times[*]}" >&2
