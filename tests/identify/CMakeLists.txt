# berth_identify_lib's unit tests (no DDS, no simulator: recordings made with the core vessel model).
add_executable(berth_identify_tests test_identify.cpp)
target_link_libraries(berth_identify_tests PRIVATE berth_identify_lib GTest::gtest_main)
target_compile_options(berth_identify_tests PRIVATE ${BERTH_WARNINGS})
gtest_discover_tests(berth_identify_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit" TIMEOUT 600)
