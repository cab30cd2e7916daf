# DDS-Security tests (label `reliability`): authentication, encryption and access control with
# the material of launch_scripts/make_security.sh. Need the component executables.
add_executable(berth_sec_probe sec_probe.cpp)
target_link_libraries(berth_sec_probe PRIVATE berth_dds)
target_compile_options(berth_sec_probe PRIVATE ${BERTH_WARNINGS})

add_executable(test_security test_security.cpp)
target_link_libraries(test_security PRIVATE berth_test_harness GTest::gtest_main)
target_compile_definitions(test_security PRIVATE BERTH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_compile_options(test_security PRIVATE ${BERTH_WARNINGS})
add_dependencies(test_security berth_sec_probe)
add_dependencies(test_security berth_sim berth_perception berth_mppi)
gtest_discover_tests(test_security PROPERTIES LABELS "reliability;security" TIMEOUT 300)
