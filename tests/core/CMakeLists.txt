# Tests of the ground floor (berth_core, no DDS).
add_executable(berth_core_tests test_parameters.cpp test_vessel_model.cpp)
target_link_libraries(berth_core_tests PRIVATE berth_core GTest::gtest_main)
target_compile_options(berth_core_tests PRIVATE ${BERTH_WARNINGS})
gtest_discover_tests(berth_core_tests PROPERTIES LABELS "unit")
