# Cross-compiling Berth's DDS-free libraries and their unit tests for aarch64 (Jetson, Raspberry
# Pi) with Debian's cross toolchain; ctest runs the test binaries under qemu-user.
#
#   cmake -S . -B build-aarch64 -DCMAKE_TOOLCHAIN_FILE=tests/cross/aarch64-linux-gnu.cmake \
#         -DBERTH_LIBRARIES_ONLY=ON -DBERTH_AARCH64_DEPS=<root of the extracted arm64 yaml-cpp>
#
# Debian packages: g++-aarch64-linux-gnu, libc6-dev-arm64-cross, qemu-user. yaml-cpp for arm64 is
# not installed but extracted (tests/cross/run_aarch64.sh explains why) into BERTH_AARCH64_DEPS,
# which is searched like a sysroot. Everything else is looked up only under the target roots, so
# no x86-64 library is ever linked; the one exception is Eigen, header-only and the same for every
# architecture, taken from the host.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

# The target's libraries as Debian's *-arm64-cross packages install them, plus the extracted
# arm64 packages. Cache variables reach try_compile through CMAKE_TRY_COMPILE_PLATFORM_VARIABLES.
set(BERTH_AARCH64_DEPS "" CACHE PATH "Root of extracted arm64 Debian packages (usr/lib/aarch64-linux-gnu, usr/include)")
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES BERTH_AARCH64_DEPS)
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu ${BERTH_AARCH64_DEPS})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# Header-only and architecture-independent: the host's Eigen config (its include directory is
# /usr/include/eigen3 alone, so no other host header comes with it).
set(Eigen3_DIR /usr/share/eigen3/cmake CACHE PATH "Eigen3Config.cmake (header-only, from the host)")

# ctest and gtest_discover_tests run the test binaries through this; -L: the target's dynamic
# loader and libraries (libc, libstdc++) from the cross packages.
find_program(BERTH_QEMU_AARCH64 NAMES qemu-aarch64 qemu-aarch64-static REQUIRED)
set(CMAKE_CROSSCOMPILING_EMULATOR ${BERTH_QEMU_AARCH64} -L /usr/aarch64-linux-gnu)
