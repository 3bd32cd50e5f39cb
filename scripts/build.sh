#!/usr/bin/env bash
# Installs missing Debian packages, configures (once) and builds incrementally into build/.
# Environment: ASV_BUILD_DIR (default build), CI=true turns warnings into errors and requires every
# test to be registered (ASV_REQUIRE_ALL_TESTS).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${ASV_BUILD_DIR:-$root/build}"
"$root/scripts/install-deps.sh"
werror=OFF
[ "${CI:-}" = "true" ] && werror=ON
generator=()
command -v ninja >/dev/null 2>&1 && generator=(-G Ninja)
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$root" -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DASV_WERROR="$werror" -DASV_REQUIRE_ALL_TESTS="$werror" >&2
else
  cmake -S "$root" -B "$build" -DASV_WERROR="$werror" -DASV_REQUIRE_ALL_TESTS="$werror" >/dev/null
fi
cmake --build "$build" -j "$(nproc)" >&2
