#!/usr/bin/env bash
# The whole test suite: installs missing Debian packages, builds, runs ctest (unit and
# multi-process tests). Extra arguments go to ctest, e.g. `-L unit` or `-R Dds`.
#
#   launch_scripts/run_tests.sh [--sanitize] [ctest args]
#
# In CI (env CI=true) or with --sanitize, three more stages follow the normal build + ctest:
#   asan  -DBERTH_SANITIZE=ON (AddressSanitizer + UBSan, g++) in build-asan/: every unit test,
#         the fuzz corpora, and the multi-process tests that drive each component's code paths
#         (BERTH_ASAN_TESTS below; docs/reliability.md says which and why), with
#         ASAN_OPTIONS/UBSAN_OPTIONS that stop at the first report (tests/fuzz/sanitizers/*.supp
#         suppress third-party code only); extra ctest args apply to it too;
#   tsan  the MPPI library tests (thread pool, optimizer, controller) built with
#         -DBERTH_SANITIZE_THREAD=ON (ThreadSanitizer) in build-tsan/, stopping at the first
#         report: the one piece of lock-free code in Berth is the rollouts' thread pool;
#   fuzz  tests/fuzz/run_fuzzers.sh: the five libFuzzer targets (clang), one per core, for
#         BERTH_FUZZ_SECONDS (default here 15: three rounds on two cores, 50 s; a smoke run for every
#         change; run_fuzzers.sh --seconds N fuzzes longer) each.
# Every stage runs even if an earlier one failed; the exit code is non-zero if any failed.
# Stage timings are printed at the end and written to build/test-stages.txt.
source "$(dirname "$0")/common.sh"

sanitize=0
[ "${CI:-}" = true ] && sanitize=1
ctest_args=()
for a in "$@"; do
  case "$a" in
    --sanitize) sanitize=1 ;;
    *) ctest_args+=("$a") ;;
  esac
done

berth_install_deps

stages=() failed=()
stage() {  # stage NAME COMMAND...: runs, times and records it
  local name=$1 t0=$SECONDS rc=0
  shift
  berth_log "stage $name"
  "$@" || rc=$?
  stages+=("$(printf '%-12s %5d s  %s' "$name" $((SECONDS - t0)) "$([ "$rc" -eq 0 ] && echo ok || echo "FAILED ($rc)")")")
  [ "$rc" -eq 0 ] || failed+=("$name")
  return 0
}
# No retries: a test that passes only on a second try is a bug to fix, not to hide.
run_ctest() {  # run_ctest BUILD_DIR [more ctest args]
  local dir=$1
  shift
  (cd "$dir" && ctest --output-on-failure -j "${BERTH_TEST_JOBS:-$BERTH_JOBS}" --timeout "${BERTH_TEST_TIMEOUT:-600}" \
    "$@" "${ctest_args[@]}")
}

if [ "$sanitize" -eq 0 ]; then
  # The default: exactly the normal build and its ctest.
  berth_build
  cd "$BERTH_BUILD"
  berth_log "running ctest"
  exec ctest --output-on-failure -j "${BERTH_TEST_JOBS:-$BERTH_JOBS}" --timeout 600 "${ctest_args[@]}"
fi

stage build berth_build
stage test run_ctest "$BERTH_BUILD"

SUPP=$BERTH_ROOT/tests/fuzz/sanitizers
# The multi-process tests of the ASan stage: together they run every component's code (the
# whole pipeline docking, hostile DDS samples, bad parameter files and command lines, the DDS
# layer's exchange and restart, the recorder and player, the perception and simulator on their
# own; the controller alone, MppiProcess.*, repeats Docking.FrontScenario's berth_mppi). The others
# (the remaining docking scenarios, real-time faults, security, Cyclone interop, several hosts)
# run the same Berth code with other timing or scenes, and run in the normal build.
BERTH_ASAN_EXCLUDED='^(ClosedLoop\.|IdentifyWarnings\.(NoneWhen|NoGeometry|WrongThruster|QuadraticDamping|NoParameterFarOff|StdDevOver|WeakSway))'
BERTH_ASAN_TESTS='^(Docking\.FrontScenario|BadSamples\.|BadConfig\.|BadCommandLine\.|DdsExchange\.|Ros2Bag\.|PerceptionProcess\.|SimProcess\.(ConstantThrust|Missing|BadInput))'
# What those tests need, and nothing else, is built with ASan: the executables ctest runs for
# them (read from the normal build's ctest list — GoogleTest cases are discovered only once their
# executable is built — so a new unit test cannot be forgotten here) and the component processes
# the multi-process tests start.
BERTH_ASAN_PROCESSES=(berth_sim berth_perception berth_mppi berth_record berth_play berth_detect berth_test_controller
  berth_bench_dds)
asan_test_executables() {  # asan_test_executables BUILT_DIR: target names of the tests' commands
  local dir=$1
  ctest_commands() {
    (cd "$dir" && ctest --show-only=json-v1 "$@") | "$BERTH_PYTHON" -c '
import json, sys
bin_dir = sys.argv[1] + "/bin/"
for t in json.load(sys.stdin)["tests"]:
    cmd = t.get("command") or [""]
    if cmd[0].startswith(bin_dir):
        print(cmd[0][len(bin_dir):])' "$dir"
  }
  { ctest_commands -L '^(unit|fuzz)$' -E "$BERTH_ASAN_EXCLUDED" && ctest_commands -R "$BERTH_ASAN_TESTS"; } | sort -u
}
asan_build() {
  local dir=$BERTH_ROOT/build-asan
  berth_log "building the ASan suite in $dir (-j$BERTH_JOBS)"
  # -O1, as the sanitizers' authors advise: 2-3x faster to compile than -O3 for the Eigen-heavy
  # units (optimizer.cpp: 23 s instead of 65 s with ASan), and it still finds what -O3 finds.
  cmake -S "$BERTH_ROOT" -B "$dir" -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -DNDEBUG" \
    -DBERTH_SANITIZE=ON -DBERTH_BUILD_BENCHMARKS=OFF >/dev/null || return 1
  local tests
  tests=$(asan_test_executables "$BERTH_BUILD") && [ -n "$tests" ] ||
    { berth_log "no test executables found in $BERTH_BUILD's ctest list"; return 1; }
  berth_log "ASan targets: ${BERTH_ASAN_PROCESSES[*]} $(echo $tests)"
  # One target depending on them all (berth_suite): several --target goals would build one by one.
  local suite
  suite=$(echo "${BERTH_ASAN_PROCESSES[*]} $tests" | tr -s ' \n' ';')
  cmake -S "$BERTH_ROOT" -B "$dir" "-DBERTH_SUITE_TARGETS=${suite%;}" >/dev/null &&
    cmake --build "$dir" -j "$BERTH_JOBS" --target berth_suite
}
asan_test() {
  # halt_on_error/abort_on_error: the first report fails the process, hence the test (child
  # component processes inherit these). detect_leaks: LeakSanitizer at exit.
  # new_delete_type_mismatch=0: Fast DDS 2.9's own RTPSReader destructor deletes with a
  # mismatched size (third-party, reported on every reader teardown); nothing else is relaxed.
  # The real-time fault tests check wall-clock behaviour (watchdog within 0.5 s, 2-4x real
  # time) and the ASan build runs the pipeline about 4x slower than real time: they are not in
  # BERTH_ASAN_TESTS. Their code paths run under ASan in the lockstep tests.
  local -x ASAN_OPTIONS=halt_on_error=1:abort_on_error=1:detect_leaks=1:check_initialization_order=1:strict_init_order=1:detect_odr_violation=1:new_delete_type_mismatch=0
  local -x LSAN_OPTIONS=suppressions=$SUPP/lsan.supp:print_suppressions=0
  local -x UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1:suppressions=$SUPP/ubsan.supp
  local -x BERTH_TEST_TIMEOUT=${BERTH_TEST_TIMEOUT:-1200}
  local rc=0
  # The closed-loop runs (ClosedLoop.*: 1-3 s natively, 7 min each under ASan) repeat the
  # controller cycles that the Optimizer/Controller unit tests and Docking.FrontScenario already
  # run under ASan, and the identification-warning cases (IdentifyWarnings.*, 0.2-1.7 s natively,
  # ~10x under ASan) repeat the fit that Identify.* run under ASan with other recordings: they
  # run in the normal build only, but the one that drives the fit into non-finite values.
  run_ctest "$BERTH_ROOT/build-asan" -L '^(unit|fuzz)$' -E "$BERTH_ASAN_EXCLUDED" || rc=1
  run_ctest "$BERTH_ROOT/build-asan" -R "$BERTH_ASAN_TESTS" || rc=1
  return $rc
}
stage asan-build asan_build
stage asan-test asan_test
tsan_test() {
  # Only the MPPI library's tests: Fast DDS is not built with ThreadSanitizer, so the component
  # processes would report its internals, not Berth's code.
  local dir=$BERTH_ROOT/build-tsan
  berth_log "building berth_mppi_tests in $dir (ThreadSanitizer, -j$BERTH_JOBS)"
  cmake -S "$BERTH_ROOT" -B "$dir" -DCMAKE_BUILD_TYPE=Release -DBERTH_SANITIZE_THREAD=ON \
    -DBERTH_BUILD_BENCHMARKS=OFF >/dev/null &&
    cmake --build "$dir" -j "$BERTH_JOBS" --target berth_mppi_tests &&
    TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 "$dir/bin/berth_mppi_tests" \
      --gtest_filter='ThreadPool.*:Optimizer.*:Controller.*' --gtest_brief=1
}
stage tsan tsan_test
stage aarch64 bash "$BERTH_ROOT/tests/cross/run_aarch64.sh"
stage fuzz bash "$BERTH_ROOT/tests/fuzz/run_fuzzers.sh" --seconds "${BERTH_FUZZ_SECONDS:-15}"

{
  echo "stage        time     result"
  printf '%s\n' "${stages[@]}"
  echo "total        $SECONDS s"
} | tee "$BERTH_BUILD/test-stages.txt" >&2
if [ ${#failed[@]} -gt 0 ]; then
  berth_log "failed stages: ${failed[*]}"
  exit 1
fi
berth_log "all stages passed"
