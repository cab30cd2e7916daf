# Generates C++ types for every IDL with fastddsgen -typeros2 (ROS 2 type names
# pkg::msg::dds_::Name_) into ${CMAKE_BINARY_DIR}/gen/<pkg>/msg at build time. Nothing generated
# is committed. One fastddsgen run for all files (one JVM start); its flat output is then sorted
# into per-package folders, because the generated headers include "pkg/msg/Name.h".
find_program(FASTDDSGEN fastddsgen REQUIRED)

# Every IDL of Berth, listed: a missing file is a configure error, a new one is added here.
set(berth_idl_names
  berth_msgs/msg/BerthDetection.idl
  berth_msgs/msg/BerthDetectionArray.idl
  berth_msgs/msg/DockDetection.idl
  berth_msgs/msg/EpisodeStatus.idl
  berth_msgs/msg/ThrustCommand.idl
  berth_msgs/msg/ThrusterStatus.idl
  berth_msgs/msg/WallSegment.idl
  builtin_interfaces/msg/Duration.idl
  builtin_interfaces/msg/Time.idl
  diagnostic_msgs/msg/DiagnosticArray.idl
  diagnostic_msgs/msg/DiagnosticStatus.idl
  diagnostic_msgs/msg/KeyValue.idl
  geometry_msgs/msg/Point.idl
  geometry_msgs/msg/Pose.idl
  geometry_msgs/msg/PoseStamped.idl
  geometry_msgs/msg/PoseWithCovariance.idl
  geometry_msgs/msg/Quaternion.idl
  geometry_msgs/msg/Transform.idl
  geometry_msgs/msg/TransformStamped.idl
  geometry_msgs/msg/Twist.idl
  geometry_msgs/msg/TwistWithCovariance.idl
  geometry_msgs/msg/Vector3.idl
  nav_msgs/msg/Odometry.idl
  nav_msgs/msg/Path.idl
  rmw_dds_common/msg/Gid.idl
  rmw_dds_common/msg/NodeEntitiesInfo.idl
  rmw_dds_common/msg/ParticipantEntitiesInfo.idl
  rosgraph_msgs/msg/Clock.idl
  sensor_msgs/msg/CompressedImage.idl
  sensor_msgs/msg/LaserScan.idl
  std_msgs/msg/Bool.idl
  std_msgs/msg/ColorRGBA.idl
  std_msgs/msg/Header.idl
  std_msgs/msg/String.idl
  tf2_msgs/msg/TFMessage.idl
  visualization_msgs/msg/Marker.idl
  visualization_msgs/msg/MarkerArray.idl
  visualization_msgs/msg/MeshFile.idl
  visualization_msgs/msg/UVCoordinate.idl)
set(BERTH_IDL_FILES)
foreach(name ${berth_idl_names})
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${name})
    message(FATAL_ERROR "idl/CMakeLists.txt lists ${name}, which does not exist")
  endif()
  list(APPEND BERTH_IDL_FILES ${CMAKE_CURRENT_SOURCE_DIR}/${name})
endforeach()
set(BERTH_IDL_FILES ${BERTH_IDL_FILES} PARENT_SCOPE)  # also for the Cyclone DDS interop types
set(gen_root ${CMAKE_BINARY_DIR}/gen)
set(gen_flat ${CMAKE_BINARY_DIR}/gen_flat)
set(outputs)
set(sources)
set(copy_cmds)
foreach(idl ${BERTH_IDL_FILES})
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${idl})
  get_filename_component(dir ${rel} DIRECTORY)
  get_filename_component(name ${rel} NAME_WE)
  foreach(suffix .h .cxx PubSubTypes.h PubSubTypes.cxx)
    list(APPEND outputs ${gen_root}/${dir}/${name}${suffix})
    list(APPEND copy_cmds COMMAND ${CMAKE_COMMAND} -E copy_if_different ${gen_flat}/${name}${suffix}
         ${gen_root}/${dir}/${name}${suffix})
  endforeach()
  list(APPEND sources ${gen_root}/${dir}/${name}.cxx ${gen_root}/${dir}/${name}PubSubTypes.cxx)
  list(APPEND mkdirs ${gen_root}/${dir})
endforeach()
list(REMOVE_DUPLICATES mkdirs)

add_custom_command(
  OUTPUT ${outputs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_flat} ${mkdirs}
  COMMAND ${FASTDDSGEN} -cs -typeros2 -replace -I ${CMAKE_CURRENT_SOURCE_DIR} -d ${gen_flat} ${BERTH_IDL_FILES}
  ${copy_cmds}
  DEPENDS ${BERTH_IDL_FILES}
  COMMENT "fastddsgen -typeros2: generating ROS 2-compatible types from idl/"
  VERBATIM)

add_library(berth_msgs_types STATIC ${sources})
target_include_directories(berth_msgs_types PUBLIC ${gen_root})
target_link_libraries(berth_msgs_types PUBLIC fastcdr fastrtps)
# Generated code is not ours to warn about.
target_compile_options(berth_msgs_types PRIVATE -w)
# 68 generated units that each parse the Fast CDR / Fast DDS headers: compiled in batches of 12
# (unity build), the largest saving of a fresh build on two cores.
set_target_properties(berth_msgs_types PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 12)
