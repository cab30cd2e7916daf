# Multi-process tests: real component processes over real Fast DDS, one private domain each.
add_library(berth_test_harness STATIC process_harness.cpp)
target_include_directories(berth_test_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(berth_test_harness PUBLIC
  BERTH_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}" BERTH_TEST_OUT_DIR="${CMAKE_BINARY_DIR}/test-output")
target_link_libraries(berth_test_harness PUBLIC GTest::gtest)
target_compile_options(berth_test_harness PRIVATE ${BERTH_WARNINGS})

add_executable(berth_bench_dds dds_pingpong.cpp)
target_link_libraries(berth_bench_dds PRIVATE berth_dds)
target_compile_options(berth_bench_dds PRIVATE ${BERTH_WARNINGS})

add_executable(test_integration_dds test_dds_exchange.cpp)
target_link_libraries(test_integration_dds PRIVATE berth_test_harness berth_dds GTest::gtest_main)
add_dependencies(test_integration_dds berth_bench_dds berth_sim)
gtest_discover_tests(test_integration_dds PROPERTIES LABELS "integration" TIMEOUT 120)

include(sim.cmake)
include(docking.cmake)
include(estop.cmake)
include(batch.cmake)
