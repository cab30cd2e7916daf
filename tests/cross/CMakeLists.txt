# The cross-architecture check (docs/portability.md): berth_cross_trajectory prints the noise, a
# simulator episode and a short MPPI closed loop with every bit; run_aarch64.sh builds it natively
# and for aarch64 and compare_trajectories.py compares the two. Not a ctest test: it needs both.
add_executable(berth_cross_trajectory cross_arch_trajectory.cpp)
target_include_directories(berth_cross_trajectory PRIVATE ${CMAKE_SOURCE_DIR}/tests/mppi)  # closed_loop.hpp
target_link_libraries(berth_cross_trajectory PRIVATE berth_simlib berth_mppi_lib)
target_compile_options(berth_cross_trajectory PRIVATE ${BERTH_WARNINGS} -Wno-maybe-uninitialized -Wno-uninitialized)
