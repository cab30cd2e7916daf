# Documentation tests (label `docs`): every command in the README's ```bash blocks is run by one
# test here and its outcome checked (tests/docs/readme_commands.py says how); a README command
# that no test covers fails Readme.EveryCommandIsTested.
find_program(BERTH_DOCS_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
set(readme_tool ${CMAKE_CURRENT_SOURCE_DIR}/readme_commands.py)
set(readme ${PROJECT_SOURCE_DIR}/README.md)
add_test(NAME Readme.EveryCommandIsTested COMMAND ${BERTH_DOCS_PYTHON3} ${readme_tool} check ${readme})
add_test(NAME Readme.CheckerRefusesUncoveredCommands COMMAND ${BERTH_DOCS_PYTHON3} ${readme_tool} self-test)
add_test(NAME Launcher.EveryOptionGivesEachComponentACommandLineItAccepts
         COMMAND ${BERTH_DOCS_PYTHON3} ${readme_tool} launcher ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
set_tests_properties(Readme.EveryCommandIsTested Readme.CheckerRefusesUncoveredCommands
                     Launcher.EveryOptionGivesEachComponentACommandLineItAccepts PROPERTIES LABELS "docs" TIMEOUT 60)

# The layer rules of docs/architecture.md: on the includes of every folder, on the built binaries.
set(layers_tool ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py)
add_test(NAME Architecture.EachFolderIncludesOnlyTheLayersItMayUse
         COMMAND ${BERTH_DOCS_PYTHON3} ${layers_tool} includes ${PROJECT_SOURCE_DIR})
add_test(NAME Architecture.NoComponentBinaryHoldsAnotherComponentsLibrary
         COMMAND ${BERTH_DOCS_PYTHON3} ${layers_tool} binaries ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
add_test(NAME Architecture.LayerCheckerCatchesViolations COMMAND ${BERTH_DOCS_PYTHON3} ${layers_tool} self-test)
set_tests_properties(Architecture.EachFolderIncludesOnlyTheLayersItMayUse
                     Architecture.NoComponentBinaryHoldsAnotherComponentsLibrary
                     Architecture.LayerCheckerCatchesViolations PROPERTIES LABELS "docs" TIMEOUT 60)

# The size rule of docs/architecture.md: no function over 80 lines, no file over 400, in the
# libraries and the component mains (a `size-exempt:` comment at a file's top says why not).
set(sizes_tool ${CMAKE_CURRENT_SOURCE_DIR}/check_sizes.py)
add_test(NAME Architecture.FunctionsAndFilesWithinTheirSize
         COMMAND ${BERTH_DOCS_PYTHON3} ${sizes_tool} check ${PROJECT_SOURCE_DIR})
add_test(NAME Architecture.SizeCheckerCatchesViolations COMMAND ${BERTH_DOCS_PYTHON3} ${sizes_tool} self-test)
set_tests_properties(Architecture.FunctionsAndFilesWithinTheirSize Architecture.SizeCheckerCatchesViolations
                     PROPERTIES LABELS "docs" TIMEOUT 60)

execute_process(COMMAND ${BERTH_DOCS_PYTHON3} ${readme_tool} names OUTPUT_VARIABLE readme_examples
                COMMAND_ERROR_IS_FATAL ANY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${readme_tool})
string(REPLACE "\n" ";" readme_examples "${readme_examples}")
foreach(example ${readme_examples})
  if(example STREQUAL "")
    continue()
  endif()
  add_test(NAME Readme.${example}
           COMMAND ${BERTH_DOCS_PYTHON3} ${readme_tool} run ${example} ${readme} ${CMAKE_BINARY_DIR}/test-output/readme)
  # Real-time runs take their simulated time in wall time; the rest are lockstep runs of seconds.
  set_tests_properties(Readme.${example} PROPERTIES LABELS "docs" TIMEOUT 400)
endforeach()
# Long tests start first (a higher COST first; see tests/campaign/CMakeLists.txt).
set_tests_properties(Readme.tests_unit Readme.run_realtime PROPERTIES COST 1000)
