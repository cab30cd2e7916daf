# End-to-end and per-component multi-process tests (sim + perception + MPPI over DDS).
add_library(berth_docking_harness STATIC docking_harness.cpp)
target_link_libraries(berth_docking_harness PUBLIC berth_test_harness)
target_compile_options(berth_docking_harness PRIVATE ${BERTH_WARNINGS})

add_executable(test_integration_docking test_docking.cpp)
target_link_libraries(test_integration_docking PRIVATE berth_docking_harness GTest::gtest_main)
add_dependencies(test_integration_docking berth_sim berth_perception berth_mppi)
gtest_discover_tests(test_integration_docking PROPERTIES LABELS "integration;docking" TIMEOUT 1200)

add_executable(test_integration_perception test_perception_process.cpp)
target_link_libraries(test_integration_perception PRIVATE berth_test_harness berth_dds GTest::gtest_main)
add_dependencies(test_integration_perception berth_sim berth_perception berth_test_controller)
gtest_discover_tests(test_integration_perception PROPERTIES LABELS "integration" TIMEOUT 300)
