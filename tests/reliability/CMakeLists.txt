# Reliability tests (issue "Reliability and security"): faults injected into the running
# multi-process system (real-time mode), bad configuration / command lines / DDS samples.
# Each test runs the real executables on a leased DDS domain (tests/integration harness).
foreach(t faults bad_input bad_samples)
  add_executable(test_reliability_${t} test_${t}.cpp)
  target_include_directories(test_reliability_${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(test_reliability_${t} PRIVATE berth_docking_harness berth_dds GTest::gtest_main)
  target_compile_options(test_reliability_${t} PRIVATE ${BERTH_WARNINGS})
  target_compile_definitions(test_reliability_${t} PRIVATE BERTH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(test_reliability_${t} berth_sim berth_perception berth_mppi berth_test_controller)
endforeach()
gtest_discover_tests(test_reliability_faults PROPERTIES LABELS "reliability" TIMEOUT 300)
gtest_discover_tests(test_reliability_bad_input PROPERTIES LABELS "reliability" TIMEOUT 300)
gtest_discover_tests(test_reliability_bad_samples PROPERTIES LABELS "reliability" TIMEOUT 200)
