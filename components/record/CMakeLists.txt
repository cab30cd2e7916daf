# berth_record / berth_play: rosbag2 (MCAP or sqlite3) recording and replay of Berth topics.
find_package(SQLite3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)  # Debian: libzstd-dev

# The .msg definitions MCAP schemas carry (the types berth_record records and their fields'
# types), embedded into berth_bag. Each must exist beside its .idl (Ros2Msgs.* checks they agree).
set(berth_msg_names
  berth_msgs/msg/DockDetection.msg
  berth_msgs/msg/EpisodeStatus.msg
  berth_msgs/msg/ThrustCommand.msg
  berth_msgs/msg/ThrusterStatus.msg
  berth_msgs/msg/WallSegment.msg
  builtin_interfaces/msg/Duration.msg
  builtin_interfaces/msg/Time.msg
  geometry_msgs/msg/Point.msg
  geometry_msgs/msg/Pose.msg
  geometry_msgs/msg/PoseStamped.msg
  geometry_msgs/msg/PoseWithCovariance.msg
  geometry_msgs/msg/Quaternion.msg
  geometry_msgs/msg/Transform.msg
  geometry_msgs/msg/TransformStamped.msg
  geometry_msgs/msg/Twist.msg
  geometry_msgs/msg/TwistWithCovariance.msg
  geometry_msgs/msg/Vector3.msg
  nav_msgs/msg/Odometry.msg
  nav_msgs/msg/Path.msg
  rosgraph_msgs/msg/Clock.msg
  sensor_msgs/msg/CompressedImage.msg
  sensor_msgs/msg/LaserScan.msg
  std_msgs/msg/Bool.msg
  std_msgs/msg/ColorRGBA.msg
  std_msgs/msg/Header.msg
  tf2_msgs/msg/TFMessage.msg
  visualization_msgs/msg/Marker.msg
  visualization_msgs/msg/MarkerArray.msg
  visualization_msgs/msg/MeshFile.msg
  visualization_msgs/msg/UVCoordinate.msg)
set(MSGS)
foreach(name ${berth_msg_names})
  set(msg ${CMAKE_SOURCE_DIR}/idl/${name})
  if(NOT EXISTS ${msg})
    message(FATAL_ERROR "components/record/CMakeLists.txt lists ${name}, which does not exist")
  endif()
  list(APPEND MSGS ${msg})
endforeach()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${MSGS})
set(OUT ${CMAKE_CURRENT_BINARY_DIR}/gen/berth_msg_table.inc)
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_msgs.cmake)

# The bag format alone (no DDS): usable by tests and tools.
add_library(berth_bag STATIC
  src/bag.cpp
  src/sqlite_storage.cpp
  src/mcap_storage.cpp
  src/mcap_records.cpp
  src/mcap_writer.cpp
  src/mcap_reader.cpp
  src/msg_definitions.cpp)
target_include_directories(berth_bag PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(berth_bag PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/gen)
target_link_libraries(berth_bag PUBLIC SQLite::SQLite3 yaml-cpp PRIVATE PkgConfig::ZSTD)
target_compile_options(berth_bag PRIVATE ${BERTH_WARNINGS})

# Raw-CDR DDS type and the Berth topic table.
add_library(berth_record_lib STATIC src/raw_cdr.cpp)
target_include_directories(berth_record_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(berth_record_lib PUBLIC berth_bag berth_dds)
target_compile_options(berth_record_lib PRIVATE ${BERTH_WARNINGS})

add_executable(berth_record app/record_main.cpp)
target_link_libraries(berth_record PRIVATE berth_record_lib)
target_compile_options(berth_record PRIVATE ${BERTH_WARNINGS})

add_executable(berth_play app/play_main.cpp)
target_link_libraries(berth_play PRIVATE berth_record_lib)
target_compile_options(berth_play PRIVATE ${BERTH_WARNINGS})
