# berth_bag without DDS: the MCAP writer and reader (round trips, chunks, zstd, the bytes against
# the specification, corrupt files), the ros2msg schema texts.
add_executable(test_record test_mcap.cpp)
target_link_libraries(test_record PRIVATE berth_bag GTest::gtest_main)
target_compile_options(test_record PRIVATE ${BERTH_WARNINGS})
gtest_discover_tests(test_record PROPERTIES LABELS "unit")
