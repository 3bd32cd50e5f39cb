#!/usr/bin/env bash
# Every benchmark in one go, side by side with the references, the plots, and the page
# docs/benchmarks.md made from their output (bench/page.sh; ASV_BENCH_PAGE writes it elsewhere):
#   OUT/stereo.md, OUT/handeye.md, OUT/handeye_heldout.md, OUT/handeye_scale.md, OUT/vision.txt, OUT/scene.md, OUT/servo.md, OUT/servo_vs_revision.md, OUT/lcm_latency.md, OUT/lcm_images.md
#   and their CSV data, OUT/stereo_tail.png, OUT/handeye_accuracy.png, OUT/lcm_latency.png (gnuplot).
# Prints how long each part took. The hand-eye and vision benches run on one thread: they set
# OpenCV, OpenMP, Eigen (and OpenBLAS, if loaded) to one thread themselves and print the setting;
# OMP_NUM_THREADS / OPENBLAS_NUM_THREADS = 1 are exported to them too, so the libraries start that way.
# Usage: bench/run.sh [OUT_DIR] [BUILD_DIR]   (default out/bench, build). The servo and LCM parts need
# the asv executable; the LCM part needs root (network namespace, SCHED_FIFO): without them those parts
# are skipped and say so.
# Environment: ASV_BENCH_TRIALS (hand-eye trials per cell, default 20), ASV_TWO_HOSTS_SECONDS (the
# two-host soak, default 600), ASV_LCM_RUNS (LCM latency runs
# per scheduling mode, default 1; see bench/lcm_latency.sh), ASV_BENCH_ONLY (plots only: skip the runs
# and plot the CSV files already in OUT_DIR).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$root/out/bench}"
build="${2:-$root/build}"
mkdir -p "$out"
out="$(cd "$out" && pwd)"
trials="${ASV_BENCH_TRIALS:-20}"
two_hosts_s="${ASV_TWO_HOSTS_SECONDS:-600}"
page="${ASV_BENCH_PAGE:-$root/docs/benchmarks.md}"
command -v gnuplot >/dev/null || { echo "bench/run.sh: gnuplot not found (scripts/install-deps.sh installs gnuplot-nox)" >&2; exit 2; }

started=$SECONDS
part() {  # NAME COMMAND...: runs it and prints how long it took; returns its status
  local name="$1" t0=$SECONDS rc=0
  shift
  echo "== $name" >&2
  "$@" || rc=$?  # (set -e does not reach inside a function called before ||)
  echo "== $name: $((SECONDS - t0)) s$([ "$rc" = 0 ] || echo ", failed with status $rc")" >&2
  return "$rc"
}
one_thread() { OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 "$@"; }

if [ -z "${ASV_BENCH_ONLY:-}" ]; then
  for exe in asv_bench_stereo asv_bench_handeye asv_bench_vision; do
    [ -x "$build/bin/$exe" ] || { echo "bench/run.sh: $build/bin/$exe missing: build first (scripts/build.sh)" >&2; exit 2; }
  done
  part stereo "$build/bin/asv_bench_stereo" --markdown "$out/stereo.md" --csv "$out/stereo_tail.csv" > /dev/null
  part "hand-eye ($trials trials per cell)" \
    one_thread "$build/bin/asv_bench_handeye" --trials "$trials" --markdown "$out/handeye.md" --csv "$out/handeye.csv" > /dev/null
  part vision one_thread "$build/bin/asv_bench_vision" > "$out/vision.txt"
  [ -x "$build/bin/asv_bench_stereo_calibration" ] && part "stereo calibration (Bouguet's pairs)" "$build/bin/asv_bench_stereo_calibration" > "$out/stereo_calibration.md"
  [ -x "$build/bin/asv_bench_scene" ] && part "scene renderer" one_thread "$build/bin/asv_bench_scene" > "$out/scene.md"
  [ -x "$build/bin/asv_bench_track" ] && part "asv track on rendered footage" one_thread "$build/bin/asv_bench_track" > "$out/track.md"
  if [ -x "$build/bin/asv" ]; then
    part "hand-eye held out" bash "$root/bench/handeye_heldout.sh" "$build" > "$out/handeye_heldout.md"
    part "hand-eye at scale" bash "$root/bench/handeye_scale.sh" "$build" > "$out/handeye_scale.md"
    part servo bash "$root/bench/servo.sh" "$build" > "$out/servo.md"
    # The loop when issue 17 was filed, built from the history once (bench/servo_vs_revision.sh,
    # its default revision). Not fatal: a clone without that history, or a revision that no longer
    # builds here, is reported by the script, and the other parts go on.
    part "servo against the loop of issue 17" bash "$root/bench/servo_vs_revision.sh" "" "" "$build" > "$out/servo_vs_revision.md" ||
      echo "== servo against the loop of issue 17 skipped (the reason above); the other parts go on" >&2
    part tracking bash "$root/bench/tracking.sh" "$build" > "$out/tracking.md"
    part "active cameras" bash "$root/bench/active.sh" "$build" > "$out/active.md"
    if [ "$(id -u)" -eq 0 ]; then
      part "LCM latency (namespaces)" bash "$root/bench/lcm_latency.sh" "$build" "$out" > "$out/lcm_latency.md"
      part "LCM images (namespaces)" bash "$root/bench/lcm_images.sh" "$build" > "$out/lcm_images.md"
      part "LCM across two hosts (${two_hosts_s} s)" bash "$root/bench/lcm_two_hosts.sh" "$build" "$two_hosts_s" > "$out/lcm_two_hosts.md"
    else
      echo "== LCM skipped: needs root (ip netns, SCHED_FIFO)" >&2
    fi
  else
    echo "== servo and LCM skipped: $build/bin/asv missing" >&2
  fi
  if [ -d "$build/python/asv" ]; then
    part python env PYTHONPATH="$build/python" /usr/bin/python3 "$root/bench/python_bench.py" --build "$build" > "$out/python.md"
  fi
  echo "== all benchmarks: $((SECONDS - started)) s" >&2
fi

plot() {  # NAME GNUPLOT-BODY
  printf 'set terminal pngcairo size 1200,700 font ",11"\nset output "%s/%s.png"\nset datafile separator ","\nset grid\n%s\n' \
    "$out" "$1" "$2" > "$out/$1.gp"
  gnuplot "$out/$1.gp"
  echo "$out/$1.png" >&2
}

if [ -f "$out/stereo_tail.csv" ]; then
  body='set title "Relative 3D error tail, 1e6 points at 0.1 px noise (one thread)"
set logscale xy
set xrange [*:*] reverse
set xlabel "exceedance probability P(error > e)"
set ylabel "relative 3D error e"
set key top left
plot'
  sep=""
  while IFS= read -r m; do
    body+="$sep '< grep \"^$m,\" $out/stereo_tail.csv' using 2:3 with linespoints title \"$m\""
    sep=","
  done < <(tail -n +2 "$out/stereo_tail.csv" | cut -d, -f1 | awk '!seen[$0]++')
  plot stereo_tail "$body"
fi

if [ -f "$out/handeye.csv" ]; then
  # Median errors against the number of views at 0.2 deg / 0.5 mm noise, for a small hand-eye
  # rotation and for 180 deg; asv, every peer, and the ideal weights (true noise levels) dashed.
  methods=$(tail -n +2 "$out/handeye.csv" | cut -d, -f5 | awk '!seen[$0]++')
  body='set multiplot layout 2,2 title "Hand-eye: median eMc error over the trials, noise 0.2 deg / 0.5 mm"
set logscale xy
set xlabel "views N"
set key font ",7" outside right top'
  for angle in 5 180; do
    for col in 6 7; do
      unit=$([ "$col" = 6 ] && echo "rotation error (deg)" || echo "translation error (mm)")
      body+="
set title \"eMc rotation $angle deg\"
set ylabel \"$unit\"
plot"
      sep=""
      while IFS= read -r m; do
        [ "$m" = "OpenCV ANDREFF" ] || [ "$m" = "OpenCV RWHE LI" ] && [ "$col" = 7 ] && continue  # off the scale
        style="lw 1"; case "$m" in "asv refined") style="lw 3";; "ideal weights") style="lw 2 dt 2 lc rgb \"black\"";; esac
        body+="$sep '< grep \"^$angle,[0-9]*,0.2,0.5,$m,\" $out/handeye.csv' using 2:$col with linespoints $style title \"$m\""
        sep=","
      done <<< "$methods"
    done
  done
  body+="
unset multiplot"
  plot handeye_accuracy "$body"
fi

if ls "$out"/lcm_latency_*.csv > /dev/null 2>&1; then
  body='set title "Image capture -> joint command latency, four processes over udpm (2 cores)"
set xlabel "latency (ms)"
set ylabel "fraction of frames"
set key bottom right
set yrange [0:1.02]
set arrow from 5,0 to 5,1 nohead dt 2 lc "black"
set label "goal: p99 <= 5 ms" at 5.05,0.5
plot'
  sep=""
  for f in "$out"/lcm_latency_*.csv; do
    mode=$(basename "$f" .csv)
    mode=${mode#lcm_latency_}
    body+="$sep '$f' every ::1 using 1:2 with steps lw 2 title \"$mode scheduling\""
    sep=","
  done
  plot lcm_latency "$body"
fi

# The page: every part's output, stamped (bench/page.sh).
bash "$root/bench/page.sh" "$out" "$page" "$(dirname "$page")/img/bench"
