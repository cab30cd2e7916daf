# berth_core: the ground floor every Berth library stands on. No DDS, nothing of Berth above it:
# geometry and angles, the one vessel model and its parameter set, thrusters and allocation, the
# berth description, parameter files and command lines, the start-up of an executable, seeded
# random streams, JSON writing, logging.
add_library(berth_core STATIC
  src/cli.cpp
  src/component.cpp
  src/dock.cpp
  src/log.cpp
  src/parameters.cpp
  src/thrusters.cpp
  src/vessel_config.cpp)
target_include_directories(berth_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(berth_core PUBLIC Eigen3::Eigen PRIVATE yaml-cpp)
target_compile_options(berth_core PRIVATE ${BERTH_WARNINGS})
