# Multi-process tests of berth_sim.
add_executable(berth_test_controller test_controller.cpp)
target_link_libraries(berth_test_controller PRIVATE berth_dds)
target_compile_options(berth_test_controller PRIVATE ${BERTH_WARNINGS})

add_executable(test_integration_sim test_sim_process.cpp)
target_link_libraries(test_integration_sim PRIVATE berth_test_harness berth_simlib GTest::gtest_main)
target_compile_options(test_integration_sim PRIVATE ${BERTH_WARNINGS})
add_dependencies(test_integration_sim berth_sim berth_test_controller)
gtest_discover_tests(test_integration_sim PROPERTIES LABELS "integration" TIMEOUT 180)
