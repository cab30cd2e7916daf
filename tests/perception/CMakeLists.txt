# Perception tests: each stage on synthetic points with known answers, the detector and tracker,
# the berth_detect CLI (one scan; batches of files, folders and bags); and on the simulator's
# scans (through berth_test_support).
add_executable(test_perception
  test_stages.cpp
  test_detector_stages.cpp
  test_detector.cpp
  test_tracker.cpp
  test_scan_json.cpp
  test_detect_batch.cpp)
# berth_bag (DDS-free) writes the bags berth_detect --bag reads.
target_link_libraries(test_perception PRIVATE berth_perception_lib berth_bag GTest::gtest_main)
target_compile_options(test_perception PRIVATE ${BERTH_WARNINGS})
target_compile_definitions(test_perception PRIVATE
  BERTH_DETECT_EXE="$<TARGET_FILE:berth_detect>"
  BERTH_PERCEPTION_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
add_dependencies(test_perception berth_detect)
gtest_discover_tests(test_perception PROPERTIES LABELS "unit")

add_executable(test_berth_survey test_berth_survey.cpp)
target_link_libraries(test_berth_survey PRIVATE berth_perception_lib berth_test_support GTest::gtest_main)
target_compile_options(test_berth_survey PRIVATE ${BERTH_WARNINGS})
gtest_discover_tests(test_berth_survey PROPERTIES LABELS "unit")

add_executable(test_size_search test_size_search.cpp)
target_link_libraries(test_size_search PRIVATE berth_perception_lib berth_test_support GTest::gtest_main)
target_compile_options(test_size_search PRIVATE ${BERTH_WARNINGS})
gtest_discover_tests(test_size_search PROPERTIES LABELS "unit")

add_executable(test_perception_sim test_perception_sim.cpp)
target_link_libraries(test_perception_sim PRIVATE berth_perception_lib berth_test_support GTest::gtest_main)
target_compile_options(test_perception_sim PRIVATE ${BERTH_WARNINGS})
gtest_discover_tests(test_perception_sim PROPERTIES LABELS "unit")
