# berth_test_support: the simulator as a fixture for tests and benches (scans of known scenes).
# The one place where code outside sim/ and its tests links the simulator library.
add_library(berth_test_support STATIC src/scenes.cpp)
target_include_directories(berth_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(berth_test_support PUBLIC berth_core PRIVATE berth_simlib)
target_compile_options(berth_test_support PRIVATE ${BERTH_WARNINGS})
