# Tests of the MPPI library (no DDS).
add_executable(berth_mppi_tests test_noise.cpp test_optimizer.cpp test_critics.cpp test_closed_loop.cpp
  test_disturbance_observer.cpp test_thread_pool.cpp test_robustness.cpp test_controller_reset.cpp
  test_wave_predictor.cpp test_deadband.cpp test_explore.cpp test_lanes.cpp)
target_link_libraries(berth_mppi_tests PRIVATE berth_mppi_lib GTest::gtest_main)
target_compile_options(berth_mppi_tests PRIVATE ${BERTH_WARNINGS} -Wno-maybe-uninitialized -Wno-uninitialized)
gtest_discover_tests(berth_mppi_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit" TIMEOUT 600)

# Closed-loop scenario runner for tuning (front / side / behind); not run by ctest.
add_executable(mppi_scenarios scenarios.cpp)
target_link_libraries(mppi_scenarios PRIVATE berth_mppi_lib)
target_compile_options(mppi_scenarios PRIVATE ${BERTH_WARNINGS} -Wno-maybe-uninitialized -Wno-uninitialized)

# Closed loop against an imperfect plant (mismatch, delays, noise, bias, a failed thruster), for
# tuning the robustness measures; not run by ctest.
add_executable(mppi_realism realism_scenarios.cpp)
target_link_libraries(mppi_realism PRIVATE berth_mppi_lib)
target_compile_options(mppi_realism PRIVATE ${BERTH_WARNINGS} -Wno-maybe-uninitialized -Wno-uninitialized)
