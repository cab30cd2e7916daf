# ROS 2 ecosystem tests: the graph (ros_discovery_info), rosbag2 recording and replay, the
# berth_msgs .msg/.idl agreement, and a second DDS vendor (Eclipse Cyclone DDS).
if(NOT TARGET berth_sim OR NOT TARGET berth_test_controller)
  message(STATUS "tests/ros2: berth_sim or berth_test_controller not built; ROS 2 tests skipped")
  return()
endif()

add_executable(test_ros2_graph test_graph.cpp)
target_link_libraries(test_ros2_graph PRIVATE berth_test_harness berth_dds GTest::gtest_main)
target_compile_options(test_ros2_graph PRIVATE ${BERTH_WARNINGS})
add_dependencies(test_ros2_graph berth_sim berth_test_controller)
gtest_discover_tests(test_ros2_graph PROPERTIES LABELS "ros2" TIMEOUT 120)

if(TARGET berth_record AND TARGET berth_play)
  add_executable(test_ros2_bag test_record.cpp)
  target_link_libraries(test_ros2_bag PRIVATE berth_test_harness berth_record_lib GTest::gtest_main)
  target_compile_options(test_ros2_bag PRIVATE ${BERTH_WARNINGS})
  add_dependencies(test_ros2_bag berth_sim berth_test_controller berth_record berth_play)
  gtest_discover_tests(test_ros2_bag PROPERTIES LABELS "ros2" TIMEOUT 180)
endif()
