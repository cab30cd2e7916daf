#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (-fsanitize=fuzzer,address,undefined) in their own
# CMake build (the main build uses g++), then fuzzes each for a bounded time from its seed corpus
# tests/fuzz/corpus/<target>/. Exit 0 only when every target ran its time without a crash, a
# leak, a sanitizer report, an out-of-memory or a timeout.
#
#   tests/fuzz/run_fuzzers.sh [--seconds N] [--seed N] [--build DIR] [--no-build] [TARGET...]
#     TARGET: params scan_json perception cdr scan_cdr (default: all)
#     --seconds N   per target (default $BERTH_FUZZ_SECONDS or 60)
#     --build DIR   default build-fuzz/ in the repository
#     --seed N      libFuzzer's mutation seed (default $BERTH_FUZZ_SEED or 1: a run is repeatable;
#                   0 lets libFuzzer pick one)
# New inputs libFuzzer finds go to DIR/corpus/<target>/ (not the source tree); a crash input
# is written to DIR/artifacts/<target>/ and its path printed: copy it into
# tests/fuzz/corpus/<target>/ once fixed, so the ctest replay keeps checking it.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
seconds=${BERTH_FUZZ_SECONDS:-60} seed=${BERTH_FUZZ_SEED:-1} build=$ROOT/build-fuzz do_build=1 targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds=${2:?--seconds needs a number}; shift 2 ;;
    --build) build=${2:?--build needs a folder}; shift 2 ;;
    --no-build) do_build=0; shift ;;
    --seed) seed=${2:?--seed needs a number}; shift 2 ;;
    -h|--help) sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    params|scan_json|perception|cdr|scan_cdr) targets+=("$1"); shift ;;
    *) echo "run_fuzzers.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[ ${#targets[@]} -gt 0 ] || targets=(params scan_json perception cdr scan_cdr)
[[ "$seconds" =~ ^[0-9]+$ ]] || { echo "run_fuzzers.sh: --seconds '$seconds': expected an integer" >&2; exit 2; }
[[ "$seed" =~ ^[0-9]+$ ]] || { echo "run_fuzzers.sh: --seed '$seed': expected an integer >= 0" >&2; exit 2; }
CLANG=$(command -v clang++-14 || command -v clang++ || true)
[ -n "$CLANG" ] || { echo "run_fuzzers.sh: clang++ is missing (apt-get install clang libclang-rt-14-dev)" >&2; exit 1; }
log() { echo "[berth-fuzz] $*" >&2; }

if [ "$do_build" -eq 1 ]; then
  mkdir -p "$build"
  t0=$SECONDS
  # Instrument every library of ours for coverage and the sanitizers; only the fuzzer mains
  # link libFuzzer's main. PCL/Ceres are Debian's baseline x86-64 builds: BERTH_NATIVE=OFF.
  # -Wno-unknown-warning-option: the project's warning list has two g++-only flags.
  # -O1 -g: libFuzzer's advice, and half the compile time of -O2 for the Eigen/PCL units.
  cmake -S "$ROOT" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g -DNDEBUG" \
    -DCMAKE_CXX_COMPILER="$CLANG" \
    -DBERTH_FUZZ=ON -DBERTH_NATIVE=OFF -DBERTH_BUILD_BENCHMARKS=OFF \
    "-DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -Wno-unknown-warning-option" \
    "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined" >"$build/cmake.log" 2>&1 ||
    { cat "$build/cmake.log" >&2; exit 1; }
  # One target depending on them all: several --target goals would build one after another.
  suite=$(printf 'fuzz_%s;' "${targets[@]}")
  cmake -S "$ROOT" -B "$build" "-DBERTH_SUITE_TARGETS=${suite%;}" >>"$build/cmake.log" 2>&1 ||
    { cat "$build/cmake.log" >&2; exit 1; }
  cmake --build "$build" -j "${BERTH_JOBS:-$(nproc)}" --target berth_suite
  log "build: $((SECONDS - t0)) s"
fi

export ASAN_OPTIONS=${ASAN_OPTIONS:-halt_on_error=1:abort_on_error=1:detect_leaks=1:detect_stack_use_after_return=1:strict_string_checks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
# One target per core at a time (libFuzzer runs one single-threaded process): the same
# -max_total_time for each, half the wall time on two cores.
fuzz_one() {  # fuzz_one TARGET: runs it, prints its verdict, exits with its status
  local t=$1 exe=$build/bin/fuzz_$1 t0=$SECONDS rc stats
  [ -x "$exe" ] || { log "$exe missing: build first"; return 1; }
  mkdir -p "$build/corpus/$t" "$build/artifacts/$t"
  set +e
  # -rss_limit_mb / -malloc_limit_mb: an input that makes a parser allocate gigabytes is a bug too.
  "$exe" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024 -max_len=16384 \
    -seed="$seed" -print_final_stats=1 -artifact_prefix="$build/artifacts/$t/" \
    "$build/corpus/$t" "$ROOT/tests/fuzz/corpus/$t" >"$build/fuzz_$t.log" 2>&1
  rc=$?
  set -e
  stats=$(grep -a -E "^stat::(number_of_executed_units|new_units_added)" "$build/fuzz_$t.log" | awk '{print $2}' | paste -sd/ -)
  if [ "$rc" -eq 0 ]; then
    log "$t: ok, $((SECONDS - t0)) s, executions/new units: ${stats:-?}"
  else
    log "$t: FAILED (exit $rc) after $((SECONDS - t0)) s; log $build/fuzz_$t.log:"
    grep -a -E "ERROR|SUMMARY|runtime error|Test unit written|deadly signal" "$build/fuzz_$t.log" | head -20 >&2
  fi
  return "$rc"
}
parallel=${BERTH_JOBS:-$(nproc)}
failed=()
pids=() names=()
for t in "${targets[@]}"; do
  fuzz_one "$t" &
  pids+=($!) names+=("$t")
  if [ ${#pids[@]} -ge "$parallel" ]; then
    wait "${pids[0]}" || failed+=("${names[0]}")
    pids=("${pids[@]:1}") names=("${names[@]:1}")
  fi
done
for i in "${!pids[@]}"; do wait "${pids[$i]}" || failed+=("${names[$i]}"); done
if [ ${#failed[@]} -gt 0 ]; then log "failed: ${failed[*]}"; exit 1; fi
log "all ${#targets[@]} fuzz targets clean (${seconds} s each)"
