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

add_executable(test_berth_survey test_berth_survey.cpp test_berth_map.cpp)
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

# The detector bench's command line: a bad N or region is refused with exit 2; one region runs alone.
if(TARGET berth_bench_detector)
  add_test(NAME perception.BenchDetectorCommandLine COMMAND bash -c [=[
    set -u; b=$0
    out=$("$b" x 2>&1); rc=$?; [ $rc -eq 2 ] && grep -q "unexpected argument 'x'" <<<"$out" || { echo "x: rc $rc: $out"; exit 1; }
    out=$("$b" 3 --region nope 2>&1); rc=$?; [ $rc -eq 2 ] && grep -q "region 'nope'" <<<"$out" || { echo "nope: rc $rc: $out"; exit 1; }
    out=$("$b" 3 --region paper/front); rc=$?
    [ $rc -eq 0 ] && grep -q '"name": "paper/front", "poses": 3' <<<"$out" && ! grep -q clutter <<<"$out" || { echo "region: rc $rc: $out"; exit 1; }
  ]=] $<TARGET_FILE:berth_bench_detector>)
  set_tests_properties(perception.BenchDetectorCommandLine PROPERTIES LABELS "unit" TIMEOUT 120)
endif()
