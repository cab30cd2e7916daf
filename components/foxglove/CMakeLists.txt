# berth_foxglove: the Foxglove WebSocket bridge (Boost.Beast, header-only, from Debian's libboost-dev).
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)

# The protocol (JSON in and out, frame headers) and the server; DDS-free.
add_library(berth_foxglove_lib STATIC src/protocol.cpp src/server.cpp)
target_include_directories(berth_foxglove_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(berth_foxglove_lib PUBLIC berth_core PRIVATE Boost::boost Threads::Threads)
target_compile_options(berth_foxglove_lib PRIVATE ${BERTH_WARNINGS})
# property_tree pulls in boost/bind.hpp, which warns unless told how to place its placeholders.
target_compile_definitions(berth_foxglove_lib PRIVATE BOOST_BIND_GLOBAL_PLACEHOLDERS)
# Beast is heavy to compile: its one translation unit stays out of the unity batches.
set_source_files_properties(src/server.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

add_executable(berth_foxglove app/foxglove_main.cpp)
target_link_libraries(berth_foxglove PRIVATE berth_foxglove_lib berth_record_lib)
target_compile_options(berth_foxglove PRIVATE ${BERTH_WARNINGS})
