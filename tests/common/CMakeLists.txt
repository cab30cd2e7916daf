# Tests of the DDS layer that need no second process.
add_executable(test_common_wire_format test_wire_format.cpp)
target_link_libraries(test_common_wire_format PRIVATE berth_dds GTest::gtest_main)
target_compile_options(test_common_wire_format PRIVATE ${BERTH_WARNINGS})
gtest_discover_tests(test_common_wire_format PROPERTIES LABELS "unit")

add_executable(test_common_shm_ports test_shm_ports.cpp)
target_link_libraries(test_common_shm_ports PRIVATE berth_dds GTest::gtest_main)
target_compile_options(test_common_shm_ports PRIVATE ${BERTH_WARNINGS})
gtest_discover_tests(test_common_shm_ports PROPERTIES LABELS "unit")
