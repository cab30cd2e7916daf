# berth_record / berth_play: rosbag2 (sqlite3) recording and replay of Berth topics.
find_package(SQLite3 REQUIRED)

# The bag format alone (no DDS): usable by tests and tools.
add_library(berth_bag STATIC src/bag.cpp)
target_include_directories(berth_bag PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(berth_bag PUBLIC SQLite::SQLite3 yaml-cpp)
target_compile_options(berth_bag PRIVATE ${BERTH_WARNINGS})

# Raw-CDR DDS type and the Berth topic table.
add_library(berth_record_lib STATIC src/raw_cdr.cpp)
target_include_directories(berth_record_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(berth_record_lib PUBLIC berth_bag berth_dds)
target_compile_options(berth_record_lib PRIVATE ${BERTH_WARNINGS})

add_executable(berth_record app/record_main.cpp)
target_link_libraries(berth_record PRIVATE berth_record_lib)
target_compile_options(berth_record PRIVATE ${BERTH_WARNINGS})

add_executable(berth_play app/play_main.cpp)
target_link_libraries(berth_play PRIVATE berth_record_lib)
target_compile_options(berth_play PRIVATE ${BERTH_WARNINGS})
