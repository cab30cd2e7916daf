# The emergency stop (/estop) over real Fast DDS: the subscription in process, a lockstep docking
# stopped and resumed, and berth_sim's relay against a controller that ignores the stop.
add_executable(test_integration_estop test_estop.cpp)
target_link_libraries(test_integration_estop PRIVATE berth_test_harness berth_dds GTest::gtest_main)
target_compile_options(test_integration_estop PRIVATE ${BERTH_WARNINGS})
add_dependencies(test_integration_estop berth_sim berth_perception berth_mppi berth_test_controller)
gtest_discover_tests(test_integration_estop PROPERTIES LABELS "integration" TIMEOUT 600)

# berth_mppi on odometry off the control grid (a GNSS/INS at its own rate and phase).
add_executable(test_integration_mppi_grid test_mppi_grid.cpp)
target_link_libraries(test_integration_mppi_grid PRIVATE berth_test_harness berth_dds GTest::gtest_main)
target_compile_options(test_integration_mppi_grid PRIVATE ${BERTH_WARNINGS})
add_dependencies(test_integration_mppi_grid berth_mppi)
gtest_discover_tests(test_integration_mppi_grid PROPERTIES LABELS "integration" TIMEOUT 120)
