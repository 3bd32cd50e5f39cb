#!/usr/bin/env bash
# The servo loop side by side with an earlier revision of asv: `asv sim` on the default scenario,
# this tree's binary and scenario against the revision's own binary and scenario (the loop as it
# ran then), in interleaved pairs (the order swapped every pair, so that the machine's drift falls
# on both alike). Prints each pair's steps per second and their ratio, then the medians, and what
# each run did (steps, final TRUE error), as markdown.
#
# The revision is built once from the repository's history (`git archive`, nothing is checked out
# in this tree) into a cache directory, and reused by the following runs.
#
# Default revision: 3bc3522, the loop when issue 17 (the realistic scene, and the loop twice as
# fast) was filed: the tag alone on a uniform field (the issue gave it 95-97 steps/s on 2 cores).
#
# Usage: bench/servo_vs_revision.sh [REVISION] [PAIRS] [BUILD_DIR]
#   REVISION  a commit of this repository's history (default 3bc3522)
#   PAIRS     interleaved pairs of runs, >= 1 (default 5)
#   BUILD_DIR this tree's build (default build)
# Environment: ASV_BENCH_CACHE, where revisions are built (default ${XDG_CACHE_HOME:-~/.cache}/asv-bench).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
rev="${1:-3bc352266cbe6637b02217ab8f5dde6a16e47dd7}"
pairs="${2:-5}"
asv="${3:-$root/build}/bin/asv"
me="bench/servo_vs_revision.sh"
[[ "$pairs" =~ ^[1-9][0-9]*$ ]] || { echo "$me: PAIRS must be a whole number >= 1, got '$pairs'" >&2; exit 2; }
[ -x "$asv" ] || { echo "$me: $asv missing: build first (scripts/build.sh)" >&2; exit 2; }
command -v git > /dev/null || { echo "$me: git not found: the revision is built from the repository's history" >&2; exit 2; }
git -C "$root" rev-parse --git-dir > /dev/null 2>&1 || { echo "$me: $root is not a git repository: the revision is built from its history" >&2; exit 2; }
sha="$(git -C "$root" rev-parse --verify --quiet "$rev^{commit}")" ||
  { echo "$me: revision '$rev' is not in this repository's history (a shallow clone? git fetch --unshallow)" >&2; exit 2; }

cache="${ASV_BENCH_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/asv-bench}/$sha"
ref="$cache/build/bin/asv"
# Built again when the cached binary no longer runs (a system library upgraded since).
if [ ! -f "$cache/built" ] || ! "$ref" --help > /dev/null 2>&1; then
  echo "$me: building ${sha:0:12} in $cache (once; the next runs reuse it)" >&2
  rm -rf "$cache"
  mkdir -p "$cache/src"
  git -C "$root" archive "$sha" | tar -x -C "$cache/src"
  generator=(-G "Unix Makefiles")
  command -v ninja > /dev/null && generator=(-G Ninja)
  # asv_cli alone: the revision's tests, benchmarks and Python module are not configured.
  cmake -S "$cache/src" -B "$cache/build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DASV_BUILD_TESTS=OFF -DASV_BUILD_BENCH=OFF \
    -DASV_BUILD_PYTHON=OFF > "$cache/configure.log" 2>&1 ||
    { echo "$me: configuring ${sha:0:12} failed, see $cache/configure.log" >&2; exit 1; }
  cmake --build "$cache/build" -j "$(nproc)" --target asv_cli > "$cache/build.log" 2>&1 ||
    { echo "$me: building ${sha:0:12} failed, see $cache/build.log" >&2; exit 1; }
  [ -x "$ref" ] || { echo "$me: ${sha:0:12} built no $ref" >&2; exit 1; }
  touch "$cache/built"
fi

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cfg_new="$root/config/scenario/default.yaml"
cfg_old="$cache/src/config/scenario/default.yaml"
run() {  # WHICH PAIR
  local out="$work/$1_$2"
  if [ "$1" = new ]; then "$asv" sim --config "$cfg_new" --out "$out" --json > /dev/null
  else "$ref" sim --config "$cfg_old" --out "$out" --json > /dev/null; fi
}
# One untimed run of each first, so that no pair starts on cold caches (or right after the build).
run old 0
run new 0
for ((i = 1; i <= pairs; ++i)); do
  if ((i % 2)); then run old "$i"; run new "$i"; else run new "$i"; run old "$i"; fi
done

python3 - "$work" "$pairs" "${sha:0:7}" "$(git -C "$root" describe --always --dirty --abbrev=7 2> /dev/null || echo this)" "$(nproc)" <<'PY'
import json, statistics, sys
work, pairs, then_name, now_name, cores = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5]
load = lambda which, i: json.load(open(f"{work}/{which}_{i}/summary.json"))
runs = [(load("old", i), load("new", i)) for i in range(1, pairs + 1)]
print(f"`asv sim`, default scenario, {cores} cores: this tree ({now_name}) against {then_name}, {pairs} interleaved pairs\n")
print(f"| pair | {then_name} steps/s | {now_name} steps/s | ratio |\n|---|---|---|---|")
ratios = []
for i, (t, n) in enumerate(runs, 1):
    ratios.append(n["steps_per_second"] / t["steps_per_second"] if t["steps_per_second"] else float("nan"))
    print(f"| {i} | {t['steps_per_second']:.1f} | {n['steps_per_second']:.1f} | {ratios[-1]:.2f} |")
med = lambda which: statistics.median(r[which]["steps_per_second"] for r in runs)
print(f"| median | {med(0):.1f} | {med(1):.1f} | {statistics.median(ratios):.2f} (pairs {min(ratios):.2f}-{max(ratios):.2f}) |\n")
print("| revision | steps | final TRUE error | the same in every pair |\n|---|---|---|---|")
for name, k in ((then_name, 0), (now_name, 1)):
    r = runs[0][k]
    e = r["final_true_error"]
    fmt = lambda v, f: "n/a" if v is None else format(v, f)  # a non-finite error is null in summary.json
    same = all(x[k]["iterations"] == r["iterations"] and x[k]["final_true_error"] == e for x in runs)
    print(f"| {name} | {r['iterations']} | {fmt(e['translation_mm'], '.2f')} mm / {fmt(e['rotation_deg'], '.3f')} deg | {'yes' if same else 'no'} |")
PY
