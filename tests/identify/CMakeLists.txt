# berth_identify_lib's unit tests (no DDS, no simulator: recordings made with the core vessel model).
# test_identify_measured.cpp also writes bags (berth_bag, DDS-free) for the berth_identify binary.
add_executable(berth_identify_tests test_identify.cpp test_identify_measured.cpp)
target_link_libraries(berth_identify_tests PRIVATE berth_identify_lib berth_bag GTest::gtest_main)
target_compile_options(berth_identify_tests PRIVATE ${BERTH_WARNINGS})
target_compile_definitions(berth_identify_tests PRIVATE BERTH_IDENTIFY_EXE="$<TARGET_FILE:berth_identify>")
add_dependencies(berth_identify_tests berth_identify)
# Its helpers (userVessel, record, CdrOut) are its own: not merged with test_identify.cpp's.
set_source_files_properties(test_identify_measured.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
gtest_discover_tests(berth_identify_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit" TIMEOUT 600)

# The loop on the simulator through the launch scripts (processes over real Fast DDS): record ->
# identify -> compare with the truth -> dock with the identified model; and the refusals.
if(NOT BERTH_LIBRARIES_ONLY)
  find_program(BERTH_IDENTIFY_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
  foreach(mode loop bad)
    set(name IdentifyLoop.SimulatorRecordIdentifyDock)
    if(mode STREQUAL "bad")
      set(name IdentifyLoop.RefusesWhatCannotIdentifyTheModel)
    endif()
    add_test(NAME ${name} COMMAND ${BERTH_IDENTIFY_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_identify_loop.py ${mode}
             ${CMAKE_BINARY_DIR}/test-output/identify_${mode})
    set_tests_properties(${name} PROPERTIES LABELS "integration" TIMEOUT 300
                         ENVIRONMENT "BERTH_BUILD=${CMAKE_BINARY_DIR}")
  endforeach()
endif()
