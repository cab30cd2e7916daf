cmake_minimum_required(VERSION 3.22)
project(berth VERSION 0.1.0 LANGUAGES CXX)

# Berth: LiDAR-only MPPI docking of a fully actuated surface vessel.
# Algorithms are plain C++ libraries (sim/, components/*/); DDS lives in components/common/dds
# and the thin component mains. See README.md and docs/.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(BERTH_BUILD_TESTS "Build the tests" ON)
option(BERTH_BUILD_BENCHMARKS "Build the benchmark binaries" ON)
# -march=native: the rollouts' 16-float SIMD lanes become one AVX-512 register on the development
# machine. Default on for native x86-64 builds only; elsewhere (aarch64, cross builds) Eigen
# picks the target's own vector unit (NEON on aarch64) from the compiler's defaults.
set(berth_native_default OFF)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64)$" AND NOT CMAKE_CROSSCOMPILING)
  set(berth_native_default ON)
endif()
option(BERTH_NATIVE "Compile for this machine's CPU (-march=native)" ${berth_native_default})
option(BERTH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BERTH_SANITIZE_THREAD "Build with ThreadSanitizer (CI builds only the MPPI library tests with it)" OFF)
# The aarch64 cross build (tests/cross/, docs/portability.md) builds the libraries without DDS:
# no Fast DDS, PCL, Ceres or Cyclone DDS is looked for, no component, no multi-process test.
option(BERTH_LIBRARIES_ONLY
  "Build only the DDS-free libraries berth_core, berth_simlib, berth_mppi_lib and their unit tests" OFF)

# Unity builds: each target's sources compiled in batches, so the heavy headers (Fast DDS, Eigen,
# GoogleTest) are parsed once a batch instead of once a file: the build and the CI's sanitizer
# builds take about a third less time (docs/benchmarks.md, "CI"). Files that must be built on
# their own (PCL/Ceres with their own flags) set SKIP_UNITY_BUILD_INCLUSION.
option(BERTH_UNITY "Build each target's sources in unity batches (faster full builds)" ON)
set(CMAKE_UNITY_BUILD ${BERTH_UNITY})
set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)

set(BERTH_WARNINGS -Wall -Wextra -Wpedantic -Wshadow=local -Wno-unused-parameter -Wno-restrict)
if(BERTH_NATIVE)
  add_compile_options(-march=native)
endif()
if(BERTH_SANITIZE)
  # float-cast-overflow is not part of GCC's `undefined` (it is of clang's, which the fuzz build uses).
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()

if(BERTH_SANITIZE_THREAD)
  if(BERTH_SANITIZE)
    message(FATAL_ERROR "BERTH_SANITIZE and BERTH_SANITIZE_THREAD: ThreadSanitizer cannot be combined with "
                        "AddressSanitizer; configure one build directory for each")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
if(NOT BERTH_LIBRARIES_ONLY)
  find_package(fastcdr REQUIRED)
  find_package(fastrtps 2.9 REQUIRED)
endif()

# Config files are found relative to the executable's build tree by default.
set(BERTH_CONFIG_DIR ${CMAKE_SOURCE_DIR}/config)
add_compile_definitions(BERTH_CONFIG_DIR="${BERTH_CONFIG_DIR}")

# Every library and executable is declared explicitly below and in the folders' CMakeLists; a
# missing source is a configure error. The layers (docs/architecture.md):
#   components/core     berth_core: the DDS-free ground floor everything stands on
#   sim/                berth_simlib + berth_sim        (library on core; the component adds DDS)
#   components/perception  berth_perception_lib + berth_perception, berth_detect
#   components/mppi     berth_mppi_lib + berth_mppi
#   idl/, components/common  the generated types and berth_dds, the one DDS layer
#   components/record   berth_record / berth_play (rosbag2)
#   components/identify berth_identify_lib + berth_identify (bags), berth_excite (the manoeuvre)
add_subdirectory(components/core)
if(NOT BERTH_LIBRARIES_ONLY)
  add_subdirectory(idl)
  add_subdirectory(components/common)
endif()
add_subdirectory(sim)
if(NOT BERTH_LIBRARIES_ONLY)
  add_subdirectory(components/perception)
endif()
add_subdirectory(components/mppi)
if(NOT BERTH_LIBRARIES_ONLY)
  add_subdirectory(components/record)
  add_subdirectory(components/foxglove)
endif()
if(NOT BERTH_LIBRARIES_ONLY)  # Ceres, like the perception: not in the libraries-only cross build
  add_subdirectory(components/identify)  # after record: berth_identify reads bags with berth_bag
endif()

if(BERTH_BUILD_TESTS OR BERTH_BUILD_BENCHMARKS)
  # The test-support library (the simulator as a fixture for tests and benches).
  add_subdirectory(tests/support)
endif()
if(BERTH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# One target that builds a chosen set: `cmake --build DIR --target berth_suite` with
# -DBERTH_SUITE_TARGETS="a;b;c". CMake's Makefiles build several --target goals one after another
# (.NOTPARALLEL), and a unity target is often a single batch: the CI's sanitizer, fuzz and cross
# stages built on one core. Dependencies of one target are built in parallel.
set(BERTH_SUITE_TARGETS "" CACHE STRING "targets the berth_suite target builds (CI's partial builds)")
if(BERTH_SUITE_TARGETS)
  add_custom_target(berth_suite)
  add_dependencies(berth_suite ${BERTH_SUITE_TARGETS})
endif()
