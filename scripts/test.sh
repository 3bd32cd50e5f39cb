#!/usr/bin/env bash
# The whole test suite: set-up, incremental build, every test under ctest, then the sanitizer
# build of the unit tests and the fuzzers (scripts/sanitize-and-fuzz.sh).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${ASV_BUILD_DIR:-$root/build}"
asan_build="${ASV_ASAN_BUILD_DIR:-$root/build-asan}"
# Each stage's wall time is printed at the end (where the suite's time goes).
stage() { local name="$1"; shift; local t0=$SECONDS; "$@"; times+=("$name $((SECONDS - t0)) s"); }
times=()
stage "build" "$root/scripts/build.sh"
export LCM_DEFAULT_URL=memq://   # never multicast on the host's interfaces
# The sanitizer build, cppcheck and clang-tidy run beside ctest at the lowest CPU priority: they
# take the time the tests leave idle (the network tests wait on real time, the servo runs use one
# core), and the tests, which hold under a loaded machine, keep the cores when they want them.
mkdir -p "$asan_build"
t_static=$SECONDS
nice -n 19 "$root/scripts/sanitize-and-fuzz.sh" static > "$asan_build/static.log" 2>&1 &
static_pid=$!
ctest_status=0
stage "ctest" ctest --test-dir "$build" --output-on-failure -j "$(nproc)" --timeout 600 || ctest_status=$?
# ctest is done: the static stage takes the machine at the normal priority from here on. (At the
# lowest, another build on the machine would leave it almost nothing.) Raising a priority needs
# root, as the network tests do; without it the stage keeps its own.
descendants() { local p; echo "$1"; for p in $(ps -o pid= --ppid "$1"); do descendants "$p"; done; }
renice -n 0 -p $(descendants "$static_pid") > /dev/null 2>&1 || true
static_status=0
wait "$static_pid" || static_status=$?
times+=("sanitizer build + cppcheck + clang-tidy (beside ctest) $((SECONDS - t_static)) s")
if [ "$static_status" != 0 ]; then tail -60 "$asan_build/static.log" >&2; else grep -E '^(==|FAILED)' "$asan_build/static.log" >&2 || true; fi
if [ "$ctest_status" != 0 ] || [ "$static_status" != 0 ]; then
  echo "== FAILED: ctest exit $ctest_status, sanitizer build / static checks exit $static_status" >&2
  echo "== stage times: ${times[*]}" >&2
  exit 1
fi
# Then the unit tests under ASan + UBSan (clang) and the fuzzers, for a bounded time each.
stage "sanitizer tests and fuzzers" "$root/scripts/sanitize-and-fuzz.sh" run
echo "== stage times: ${times[*]}" >&2
