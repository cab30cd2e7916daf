if(CMAKE_CROSSCOMPILING)
  # The host's GoogleTest is x86-64: build Debian's libgtest-dev sources for the target instead.
  set(BERTH_GTEST_SOURCE_DIR /usr/src/googletest CACHE PATH "GoogleTest sources built when cross-compiling")
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  add_subdirectory(${BERTH_GTEST_SOURCE_DIR} ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
  target_compile_options(gtest PRIVATE -w)  # third-party code (GCC 12 -Wrestrict false positive)
else()
  find_package(GTest REQUIRED)
endif()
include(GoogleTest)
if(BERTH_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
endif()

# One folder per layer (unit tests, no DDS) and per kind of multi-process test.
add_subdirectory(core)
if(NOT BERTH_LIBRARIES_ONLY)
  add_subdirectory(common)
endif()
add_subdirectory(sim)
if(NOT BERTH_LIBRARIES_ONLY)
  add_subdirectory(perception)
  add_subdirectory(record)  # berth_bag (components/record is not part of the libraries-only build)
  add_subdirectory(identify)  # berth_identify_lib (Ceres), and the identification loop on the simulator
endif()
add_subdirectory(mppi)
# The x86-64 / aarch64 comparison tool (tests/cross/run_aarch64.sh), in both builds: the normal
# build's copy is the x86-64 reference.
add_subdirectory(cross)
if(NOT BERTH_LIBRARIES_ONLY)  # the multi-process tests and the fuzzers
  add_subdirectory(integration)
  add_subdirectory(ros2)
  add_subdirectory(foxglove)
  add_subdirectory(security)
  add_subdirectory(netns)
  add_subdirectory(fuzz)
  add_subdirectory(reliability)
  add_subdirectory(docs)
  add_subdirectory(campaign)  # monte_carlo.sh on the local and a single-node Slurm backend
endif()
