# Tests of berth_simlib (no DDS). One executable per module; bench only with BERTH_BUILD_BENCHMARKS.
foreach(name lidar collision episode simulator scenarios realism world)
  add_executable(test_sim_${name} test_sim_${name}.cpp)
  target_link_libraries(test_sim_${name} PRIVATE berth_simlib GTest::gtest_main)
  target_compile_options(test_sim_${name} PRIVATE ${BERTH_WARNINGS})
  target_compile_definitions(test_sim_${name} PRIVATE BERTH_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(test_sim_${name} TEST_PREFIX "sim." PROPERTIES LABELS "unit")
endforeach()

if(BERTH_BUILD_BENCHMARKS)
  add_executable(berth_bench_sim bench_sim.cpp)
  target_link_libraries(berth_bench_sim PRIVATE berth_simlib)
  target_compile_options(berth_bench_sim PRIVATE ${BERTH_WARNINGS})
endif()
