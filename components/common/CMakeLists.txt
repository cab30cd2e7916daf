# berth_params / berth_cli: parameter files and command lines (no DDS).
add_library(berth_params STATIC src/parameters.cpp src/cli.cpp src/component.cpp src/log.cpp)
target_include_directories(berth_params PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(berth_params PUBLIC yaml-cpp)
target_compile_options(berth_params PRIVATE ${BERTH_WARNINGS})

# berth_dds: the one DDS layer (participant, QoS profiles, typed publishers/subscriptions).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/dds.cpp)
  add_library(berth_dds STATIC src/dds.cpp src/graph.cpp src/security.cpp src/diagnostics.cpp src/shm_ports.cpp)
  target_include_directories(berth_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(berth_dds PUBLIC berth_msgs_types berth_params berth_model fastrtps fastcdr Threads::Threads)
  target_compile_options(berth_dds PRIVATE ${BERTH_WARNINGS})
endif()
