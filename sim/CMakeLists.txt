# berth_simlib: the simulator as a plain C++ library (world, LiDAR, collision, disturbances,
# episode judging, scenarios) on the ground floor. No DDS: the component's main wraps it.
add_library(berth_simlib STATIC
  src/actuators.cpp
  src/collision.cpp
  src/disturbance.cpp
  src/episode.cpp
  src/lidar.cpp
  src/lidar_realism.cpp
  src/nav_errors.cpp
  src/realism.cpp
  src/scenarios.cpp
  src/simulator.cpp
  src/world.cpp
  src/world_file.cpp)
target_include_directories(berth_simlib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(berth_simlib PUBLIC berth_core PRIVATE yaml-cpp)
# No fused multiply-adds in the sim: symmetric thrust must give exactly zero yaw moment (straight
# surge is unstable, so a 1e-17 residue turns the vessel), and results must not depend on FMA.
target_compile_options(berth_simlib PRIVATE ${BERTH_WARNINGS} -ffp-contract=off)

# The component: berth_simlib wired to DDS.
if(NOT BERTH_LIBRARIES_ONLY)
  add_executable(berth_sim app/sim_main.cpp app/command_inbox.cpp app/episode_files.cpp app/sim_config.cpp
    app/sim_node.cpp app/sim_topics.cpp)
  target_link_libraries(berth_sim PRIVATE berth_simlib berth_dds)
  target_compile_options(berth_sim PRIVATE ${BERTH_WARNINGS})
endif()
