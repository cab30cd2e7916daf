# berth_msgs as a ROS 2 interface package (colcon build), for ROS 2 users of Berth. Berth's own
# build does not use this file: idl/CMakeLists.txt generates the same types from msg/*.idl with
# fastddsgen. tests/ros2/check_msg_idl.py keeps msg/*.msg and msg/*.idl identical.
cmake_minimum_required(VERSION 3.8)
project(berth_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)

# Only the .msg files: rosidl generates its own IDL from them (the .idl beside them is Berth's).
file(GLOB berth_msg_files RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS msg/*.msg)
rosidl_generate_interfaces(${PROJECT_NAME}
  ${berth_msg_files}
  DEPENDENCIES std_msgs geometry_msgs)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
