#!/usr/bin/env bash
# The hardening half of the test suite (called by scripts/test.sh): cppcheck on lib/ (warnings,
# performance, portability) and clang-tidy on lib/ (.clang-tidy), then
#  1. a clang build with AddressSanitizer + UndefinedBehaviorSanitizer (ASV_SANITIZE=ON) in
#     build-asan/, the unit tests run under it;
#  2. the libFuzzer harnesses of tests/fuzz (same build, ASV_FUZZ=ON), each for ASV_FUZZ_SECONDS
#     (default 20) from the committed seed corpus tests/fuzz/corpus/NAME; a crash, a sanitizer
#     report, a leak or an exception other than asv::Error fails the run and leaves the input in
#     build-asan/fuzz-NAME/ (commit it as a regression seed).
# Usage: scripts/sanitize-and-fuzz.sh [static|run]: `static` builds and runs cppcheck and clang-tidy
# only (scripts/test.sh runs it at the lowest priority beside ctest), `run` the tests and the
# fuzzers of a build made before; neither, both in turn.
# Environment: ASV_ASAN_BUILD_DIR (default build-asan), ASV_FUZZ_SECONDS.
set -euo pipefail
mode="${1:-all}"
case "$mode" in static | run | all) ;; *) echo "usage: $0 [static|run]" >&2; exit 2 ;; esac
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${ASV_ASAN_BUILD_DIR:-$root/build-asan}"
seconds="${ASV_FUZZ_SECONDS:-20}"
# --- static: the build, cppcheck, clang-tidy ---
if [ "$mode" != run ]; then
"$root/scripts/install-deps.sh"
generator=()
command -v ninja >/dev/null 2>&1 && generator=(-G Ninja)
if [ ! -f "$build/CMakeCache.txt" ]; then
  # -O1 with line tables only (readable reports, quicker to build than -O2 -g) and assertions on
  # (Eigen's bounds checks).
  CC=clang CXX=clang++ cmake -S "$root" -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" \
    -DASV_SANITIZE=ON -DASV_FUZZ=ON -DASV_BUILD_BENCH=OFF >&2
fi
# Only what runs here: the unit tests and the harnesses (not the app, the benchmarks, the CLI tests).
targets=()
for room in geometry robot camera capture stereo paper calibration handeye vision servo messaging; do targets+=("${room}_test"); done
targets+=(stereo_calibration_test)
for h in pose_yaml camera scenario lcm; do targets+=("fuzz_$h"); done
t_build=$SECONDS
cmake --build "$build" -j "$(nproc)" --target "${targets[@]}" >&2
echo "== clang build of the unit tests and harnesses: $((SECONDS - t_build)) s" >&2

echo "== cppcheck on lib/" >&2
cppcheck -j "$(nproc)" --std=c++17 --language=c++ --enable=warning,performance,portability --inline-suppr --quiet --error-exitcode=1 \
  -I "$root/lib" --suppress=missingIncludeSystem "$root/lib" >&2

# clang-tidy on every lib/ source with the checks of .clang-tidy (warnings are errors), in the
# clang build's compile database (after the build: the LCM headers are generated).
echo "== clang-tidy on lib/" >&2
t_tidy=$SECONDS
# Each file as written, without the precompiled header the build force-includes (ASV_PCH): with it
# every file's syntax tree holds all of Eigen and ViSP's image, and a small file takes 5x longer.
mkdir -p "$build/tidy"
python3 - "$build/compile_commands.json" "$build/tidy/compile_commands.json" <<'PY'
import json, re, sys
commands = json.load(open(sys.argv[1]))
for c in commands:
    c["command"] = re.sub(r" -Xclang -include-pch -Xclang \S+ -Xclang -include -Xclang \S+", "", c["command"])
json.dump(commands, open(sys.argv[2], "w"))
PY
# The static analyzer in its shallow mode: every function and every checker, with less inlining
# across calls (most of it into Eigen's templates). The deep mode took twice the analyzer's time per
# file (8.4 s against 4.3 s for lib/sim/rig_calibration.cpp), a quarter of the suite's critical path.
shallow=(-extra-arg=-Xclang -extra-arg=-analyzer-config -extra-arg=-Xclang -extra-arg=mode=shallow)
if ! run-clang-tidy -quiet -j "$(nproc)" "${shallow[@]}" -p "$build/tidy" "$root/lib/.*\.cpp\$" > "$build/clang-tidy.log" 2>&1; then
  grep -E "(error|warning):" "$build/clang-tidy.log" | sort -u >&2 || true
  echo "FAILED: clang-tidy on lib/, see $build/clang-tidy.log" >&2
  exit 1
fi
echo "== clang-tidy: $((SECONDS - t_tidy)) s" >&2

fi
[ "$mode" = static ] && exit 0

# --- run: the unit tests and the fuzzers ---
# (Before OMP_NUM_THREADS is set below: nproc reads it.)
jobs_max="$(nproc)"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$root/tests/fuzz/lsan.supp"
export LCM_DEFAULT_URL=memq://
# One OpenMP thread: Eigen's parallel GEMM (the clang build links libomp) spins on its workers'
# flags, and under ASan two such spinning threads on two cores were seen to make no progress for
# 10 minutes in stereo_calibration_test; the same code runs threaded in the plain build.
export OMP_NUM_THREADS=1
# The test binaries run two at a time (each is one process on one core), longest first, each into
# its own log; a failure prints its log.
logs="$build/sanitizer-logs"
rm -rf "$logs"
mkdir -p "$logs"
# run_job NAME COMMAND...: in the background once a slot is free; NAME.status holds its exit code.
run_job() {
  local name="$1"; shift
  while [ "$(jobs -rp | wc -l)" -ge "$jobs_max" ]; do wait -n || true; done
  ( set +e; "$@" > "$logs/$name.log" 2>&1; echo $? > "$logs/$name.status" ) &
}
# Whole servo runs repeat the same code: under the sanitizers one run with the default scenario
# and the occlusion run cover it; the 20-start sweep, the wrong-hand-eye pair, the perfect
# calibration run, the survey of a second same-id tag, the realistic-scene run (its renderer and
# detector run here in vision_test's Scene tests), the sparse-region pair and the active cameras'
# gaze over memq (their messages run here in MessagingMirror and the joint-size refusals) are left
# to the plain build (each takes 0.5-1 min here). So are the hand-eye statistics over hundreds of
# seeded sets (the uncertainty's coverage, the outlier flag's rates, the noise levels' recovery):
# the same code as the single-set tests, 50 times slower under the sanitizers.
unit_filter='-ServoSimulation.TwentySeededStartsConvergeWithinLimits:ServoSimulation.WrongHandEyeRotationShowsInTheTrueError:ServoSimulation.PerfectCalibrationReachesTheTrueGoal:ServoComponents.TheSurveyFindsASecondTagOfTheTargetsIdComingIntoView:ServoComponents.RealisticSceneDrawsOnlyWhatIsDetectedAndFindsTheSame:ServoSimulation.SparseRegionsChangeNothingButTheCost:MessagingNodes.ActiveCamerasServoAndGazeOverMemq:HandEye.UncertaintyCoversTheTrueError:HandEye.EstimatedNoiseLevelsRecoverTheGeneratingOnes:HandEyeCrossValidation.ACorruptedViewIsFlaggedAndDroppingItRecoversTheResult'
# Stereo calibration from image pairs: the synthetic rig (every solver path), the refusals and the
# AprilGrid pairs rendered and read back (the corner finder, the image loader); Bouguet's 13 real
# pairs are the same code at 40 times the work, left to the plain build.
stereo_filter='StereoCalibration.RecoversASyntheticRigAndRefusesMismatchedCorners:StereoCalibration.BadImageInputIsRefusedByName:StereoCalibration.AnAprilGridRigFromRenderedImagePairs'
echo "== unit tests under ASan + UBSan, $jobs_max at a time" >&2
t_asan=$SECONDS
cd "$build"
for room in servo messaging handeye vision calibration capture stereo paper camera robot geometry; do
  run_job "${room}_test" "$build/tests/unit/${room}_test" --gtest_filter="$unit_filter"
  [ "$room" = "messaging" ] && run_job stereo_calibration_test "$build/tests/unit/stereo_calibration_test" --gtest_filter="$stereo_filter"
done
wait
status=0
for f in "$logs"/*.status; do
  name="$(basename "$f" .status)"
  if [ "$(cat "$f")" != "0" ]; then
    cat "$logs/$name.log" >&2
    echo "FAILED under sanitizers: $name" >&2
    status=1
  else
    echo "$name: $(grep -E '^\[==========\] .* ran' "$logs/$name.log" | tail -1)" >&2
  fi
done
echo "== unit tests under the sanitizers: $((SECONDS - t_asan)) s" >&2

echo "== fuzzing, ${seconds} s per harness, $jobs_max at a time" >&2
t_fuzz=$SECONDS
for h in pose_yaml camera scenario lcm; do
  work="$build/fuzz-$h"
  mkdir -p "$work/corpus"
  run_job "fuzz_$h" bash -c "cd '$work' && '$build/tests/fuzz/fuzz_$h' -max_total_time='$seconds' -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 '$work/corpus' '$root/tests/fuzz/corpus/$h' > '$work/log.txt' 2>&1"
done
wait
for h in pose_yaml camera scenario lcm; do
  work="$build/fuzz-$h"
  if [ "$(cat "$logs/fuzz_$h.status")" != "0" ]; then
    echo "FAILED: fuzz_$h found a problem; see $work/log.txt and the crash-* file there" >&2
    tail -40 "$work/log.txt" >&2
    status=1
  else
    echo "fuzz_$h: $(grep -E 'stat::number_of_executed_units' "$work/log.txt" | awk '{print $2}') runs, no finding" >&2
  fi
done
echo "== fuzzing: $((SECONDS - t_fuzz)) s" >&2
exit $status
