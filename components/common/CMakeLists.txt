# berth_dds: the one DDS layer (participant, QoS profiles, typed publishers/subscriptions, the
# ROS 2 graph, security, diagnostics, message conversions). Only component mains, tools and
# multi-process tests link it.
add_library(berth_dds STATIC
  src/dds.cpp
  src/diagnostics.cpp
  src/estop.cpp
  src/graph.cpp
  src/security.cpp
  src/shm_ports.cpp)
target_include_directories(berth_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(berth_dds PUBLIC berth_msgs_types berth_core fastrtps fastcdr Threads::Threads)
target_compile_options(berth_dds PRIVATE ${BERTH_WARNINGS})
