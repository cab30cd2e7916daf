# berth_simlib: the simulator as a plain C++ library (world, LiDAR, collision, disturbances,
# episode judging, scenarios). No DDS: the sim component's main wraps it.
add_library(berth_simlib STATIC
  src/world.cpp
  src/lidar.cpp
  src/collision.cpp
  src/disturbance.cpp
  src/episode.cpp
  src/simulator.cpp
  src/scenarios.cpp
  src/vessel_config.cpp)
target_include_directories(berth_simlib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(berth_simlib PUBLIC berth_model berth_params)
# No fused multiply-adds in the sim: symmetric thrust must give exactly zero yaw moment (straight
# surge is unstable, so a 1e-17 residue turns the vessel), and results must not depend on FMA.
target_compile_options(berth_simlib PRIVATE ${BERTH_WARNINGS} -ffp-contract=off)
