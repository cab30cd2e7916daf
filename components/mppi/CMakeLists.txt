# berth_mppi_lib: the MPPI docking controller as a plain C++ library (no DDS).
add_library(berth_mppi_lib STATIC
  src/config.cpp
  src/optimizer.cpp
  src/controller.cpp
  src/critics/critics.cpp
  src/tools/thread_pool.cpp
  src/tools/disturbance_observer.cpp
  src/tools/latency_compensator.cpp
  src/tools/state_filter.cpp
  src/tools/wave_predictor.cpp
  src/tools/deadband_compensator.cpp
  src/tools/savitzky_golay.cpp
  src/tools/explore_vantage.cpp)
target_include_directories(berth_mppi_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(berth_mppi_lib PUBLIC berth_core Eigen3::Eigen Threads::Threads)
# GCC 12 reports false maybe-uninitialized warnings inside avx512fintrin.h for Eigen packets.
target_compile_options(berth_mppi_lib PRIVATE ${BERTH_WARNINGS} -Wno-maybe-uninitialized -Wno-uninitialized
)

if(BERTH_BUILD_BENCHMARKS)
  add_executable(berth_bench_mppi bench/bench_mppi.cpp)
  target_link_libraries(berth_bench_mppi PRIVATE berth_mppi_lib)
  target_compile_options(berth_bench_mppi PRIVATE ${BERTH_WARNINGS} -Wno-maybe-uninitialized -Wno-uninitialized)
endif()

# The component: the controller wired to DDS.
if(NOT BERTH_LIBRARIES_ONLY)
  add_subdirectory(node)
endif()
