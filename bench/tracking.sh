#!/usr/bin/env bash
# Tracking benchmark (docs/tracking.md §5): `asv sim-compare` on the three moving scenarios,
# {pbvs, tracking} x {stereo, mono} from N seeded starts with 1 gray level of image noise, side by
# side in one run; prints each scenario's table and the PBVS / tracking and stereo / mono ratios.
# Usage: bench/tracking.sh [BUILD_DIR] [SEEDS]   (default build, 3)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
asv="${1:-$root/build}/bin/asv"
seeds="${2:-3}"
[ -x "$asv" ] || { echo "bench/tracking.sh: $asv missing: build first (scripts/build.sh)" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
for s in conveyor circle turntable; do
  echo "## $s"
  echo
  "$asv" sim-compare --config "$root/config/scenario/$s.yaml" --seeds "$seeds" --out "$work/$s" --json > "$work/$s.json"
  sed -n '/^| configuration/,/^$/p' "$work/$s/compare.md"
  grep -E '^(PBVS|Pose depth)' "$work/$s/compare.md"
  echo
done
