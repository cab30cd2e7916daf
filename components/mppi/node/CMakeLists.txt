add_executable(berth_mppi mppi_main.cpp mppi_node.cpp mppi_messages.cpp)
target_link_libraries(berth_mppi PRIVATE berth_mppi_lib berth_dds)
target_compile_options(berth_mppi PRIVATE ${BERTH_WARNINGS})
