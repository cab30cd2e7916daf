#!/usr/bin/env bash
# CI stage "aarch64": cross-compiles the DDS-free libraries (berth_core, berth_simlib,
# berth_mppi_lib) and their unit tests for aarch64 with Debian's cross toolchain, and runs the
# tests under qemu-user through ctest (CMAKE_CROSSCOMPILING_EMULATOR). docs/portability.md.
#
#   tests/cross/run_aarch64.sh [ctest args]
#
# Env: BERTH_JOBS (default 2), BERTH_AARCH64_BUILD (default build-aarch64/ in the repository).
#
# yaml-cpp for arm64 is extracted, not installed: installing libyaml-cpp0.7:arm64 pulls in
# libc6:arm64, which Multi-Arch requires to be the same version as the host's libc6, so apt would
# upgrade the host's C library, and qemu's loader from libc6-arm64-cross could then pick up a
# libc.so.6 of another build. `apt-get download` + `dpkg-deb -x` of libyaml-cpp0.7 and
# libyaml-cpp-dev (arm64) into the build directory touches nothing on the host; the toolchain
# file searches that folder like a sysroot, and find_package(yaml-cpp) uses the arm64 package's
# own CMake config.
jobs=${BERTH_JOBS:-2}  # read before common.sh, which defaults BERTH_JOBS to nproc
source "$(dirname "$0")/../../launch_scripts/common.sh"

build=${BERTH_AARCH64_BUILD:-$BERTH_ROOT/build-aarch64}
deps=$build/arm64-deps
tests=(berth_core_tests test_sim_lidar test_sim_collision test_sim_episode test_sim_simulator
  test_sim_scenarios test_sim_realism test_sim_world berth_mppi_tests)
# qemu-user emulates the float SIMD through softfloat: the MPPI rollouts run ~200x slower than
# natively. The closed-loop runs (ClosedLoop.*: 0.7-4 s each natively, 1.5-20 min each under
# qemu) are left to the native stages; the cross-architecture comparison below runs a 5 s closed
# loop.
skip_under_qemu='^ClosedLoop\.'

fail() { berth_log "aarch64: $*"; exit 1; }
t0=$SECONDS
elapsed() { echo "$((SECONDS - t0)) s"; }

# 1. Host packages: the cross compiler, the target's libc, qemu-user; GoogleTest's sources
# (libgtest-dev) and Eigen come with the normal dependencies.
missing=()
for p in g++-aarch64-linux-gnu libc6-dev-arm64-cross libgtest-dev libeigen3-dev libyaml-cpp-dev; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
command -v qemu-aarch64 >/dev/null || command -v qemu-aarch64-static >/dev/null || missing+=(qemu-user)
# arm64 package lists for `apt-get download`. Debian's deb822 sources (debian.sources) name no
# Architectures:, so apt fetches every configured architecture from the same mirrors.
need_arch=0
dpkg --print-foreign-architectures | grep -qx arm64 || need_arch=1
if [ ${#missing[@]} -gt 0 ] || [ "$need_arch" -eq 1 ]; then
  command -v apt-get >/dev/null || fail "missing packages (${missing[*]}) and no apt-get: install them by hand"
  if [ "$need_arch" -eq 1 ]; then
    berth_log "aarch64: adding the arm64 architecture to dpkg (package lists only; nothing arm64 is installed)"
    berth_sudo dpkg --add-architecture arm64
  fi
  berth_log "aarch64: installing ${missing[*]:-nothing (apt-get update for arm64)}"
  berth_sudo env DEBIAN_FRONTEND=noninteractive apt-get update -qq || fail "apt-get update failed"
  if [ ${#missing[@]} -gt 0 ]; then
    berth_sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      "${missing[@]}" >/dev/null || fail "apt-get install ${missing[*]} failed"
  fi
fi

# 2. yaml-cpp for arm64, extracted into the build directory (see the header); the same version
# as the host's headers and CMake config.
yaml_version=$(dpkg-query -W -f='${Version}' libyaml-cpp-dev)
stamp=$deps/.yaml-cpp-$yaml_version
if [ ! -e "$stamp" ]; then
  berth_log "aarch64: extracting libyaml-cpp0.7:arm64 and libyaml-cpp-dev:arm64 $yaml_version into $deps"
  rm -rf "$deps" && mkdir -p "$deps/debs"  # $deps lies inside $build
  (cd "$deps/debs" && apt-get download -q "libyaml-cpp0.7:arm64=$yaml_version" "libyaml-cpp-dev:arm64=$yaml_version" \
    2>&1 | grep -v "couldn't be accessed by user '_apt'") || true
  shopt -s nullglob
  debs=("$deps"/debs/*.deb)
  [ ${#debs[@]} -eq 2 ] || fail "apt-get download of the arm64 yaml-cpp packages failed (is arm64 in dpkg --print-foreign-architectures and apt-get update run?)"
  for d in "${debs[@]}"; do dpkg-deb -x "$d" "$deps" || fail "dpkg-deb -x $d failed"; done
  touch "$stamp"
fi

# 3. Configure and build only the unit tests (the libraries come with them).
mkdir -p "$build"
berth_log "aarch64: configuring $build"
cmake -S "$BERTH_ROOT" -B "$build" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_TOOLCHAIN_FILE="$BERTH_ROOT/tests/cross/aarch64-linux-gnu.cmake" -DBERTH_AARCH64_DEPS="$deps" \
  -DBERTH_LIBRARIES_ONLY=ON -DBERTH_BUILD_BENCHMARKS=OFF >"$build/configure.log" 2>&1 ||
  { cat "$build/configure.log" >&2; fail "cmake configure failed"; }
berth_log "aarch64: building ${tests[*]} (-j$jobs)"
# One target depending on them all (berth_suite): several --target goals would build one by one.
suite=$(printf '%s;' "${tests[@]}" berth_cross_trajectory)
cmake -S "$BERTH_ROOT" -B "$build" "-DBERTH_SUITE_TARGETS=${suite%;}" >/dev/null || fail "configure failed"
cmake --build "$build" -j "$jobs" --target berth_suite || fail "build failed"
berth_log "aarch64: built ($(elapsed) since the start)"

# Every binary must really be aarch64 (a host library or compiler slipping in shows here).
for t in "${tests[@]}" berth_cross_trajectory; do
  aarch64-linux-gnu-readelf -h "$build/bin/$t" 2>/dev/null | grep -q 'Machine: *AArch64' ||
    fail "$build/bin/$t is not an aarch64 executable"
done

# 4. The tests under qemu-aarch64 (ctest prefixes the emulator). One test per core.
rc=0
berth_log "aarch64: running the unit tests under qemu-aarch64 (not: $skip_under_qemu)"
(cd "$build" && ctest --output-on-failure -j "$jobs" --timeout "${BERTH_TEST_TIMEOUT:-600}" -E "$skip_under_qemu" "$@") ||
  { berth_log "aarch64: unit tests FAILED under qemu-aarch64"; rc=1; }
berth_log "aarch64: unit tests done ($(elapsed) since the start)"

# 5. The same numbers on both architectures: berth_cross_trajectory built natively (the normal
# flags, -march=native) and for aarch64; the simulator must be bit-identical, the MPPI within the
# tolerances in compare_trajectories.py.
if [ "$(uname -m)" = x86_64 ]; then
  # The normal build's copy when it is up to date (CI builds it first), else a libraries-only one.
  ref=$build/x86-64-reference
  if [ -x "$BERTH_BUILD/bin/berth_cross_trajectory" ] && cmake --build "$BERTH_BUILD" -j "$jobs" \
       --target berth_cross_trajectory >/dev/null 2>&1; then
    ref=$BERTH_BUILD
  else
    berth_log "aarch64: building the x86-64 reference berth_cross_trajectory in $ref"
    { cmake -S "$BERTH_ROOT" -B "$ref" -DCMAKE_BUILD_TYPE=Release -DBERTH_LIBRARIES_ONLY=ON \
        -DBERTH_BUILD_BENCHMARKS=OFF >"$build/configure-x86-64-reference.log" 2>&1 &&
      cmake --build "$ref" -j "$jobs" --target berth_cross_trajectory; } || fail "x86-64 reference build failed"
  fi
  berth_log "aarch64: x86-64 reference: $ref/bin/berth_cross_trajectory"
  "$ref/bin/berth_cross_trajectory" >"$build/trajectory-x86_64.txt" || fail "x86-64 berth_cross_trajectory failed"
  qemu=$(sed -n 's/^BERTH_QEMU_AARCH64:FILEPATH=//p' "$build/CMakeCache.txt")  # as the toolchain file runs it
  "$qemu" -L /usr/aarch64-linux-gnu "$build/bin/berth_cross_trajectory" >"$build/trajectory-aarch64.txt" ||
    fail "berth_cross_trajectory failed under qemu-aarch64"
  berth_log "aarch64: x86-64 vs aarch64 (build-aarch64/trajectory-*.txt)"
  "$BERTH_PYTHON" "$BERTH_ROOT/tests/cross/compare_trajectories.py" "$build/trajectory-x86_64.txt" \
    "$build/trajectory-aarch64.txt" || { berth_log "aarch64: results differ from x86-64 beyond the tolerances"; rc=1; }
else
  berth_log "aarch64: not an x86-64 host: no cross-architecture comparison"
fi

[ "$rc" -eq 0 ] || fail "FAILED (see above)"
berth_log "aarch64: all unit tests passed under qemu-aarch64; results match x86-64 ($(elapsed))"
