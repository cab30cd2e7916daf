# berth_model: geometry and the one vessel model (header templates) + thrust allocation.
add_library(berth_model STATIC src/thrusters.cpp)
target_include_directories(berth_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(berth_model PUBLIC Eigen3::Eigen)
target_compile_options(berth_model PRIVATE ${BERTH_WARNINGS})

# The simulator library and component are added by sim/lib.cmake (owned by the sim work).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/lib.cmake AND NOT sim IN_LIST BERTH_EXCLUDE)
  include(${CMAKE_CURRENT_SOURCE_DIR}/lib.cmake)
endif()

# The component: berth_simlib wired to DDS.
if(TARGET berth_simlib AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/app/sim_main.cpp)
  add_executable(berth_sim app/sim_main.cpp)
  target_link_libraries(berth_sim PRIVATE berth_simlib berth_dds)
  target_compile_options(berth_sim PRIVATE ${BERTH_WARNINGS})
endif()
