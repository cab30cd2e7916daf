# berth_foxglove: the protocol's unit tests, and the bridge checked by Foxglove's own npm client
# and decoders during a docking run (tests/foxglove/bridge_check.mjs); the listen address and the
# drops in /diagnostics with the small clients of tests/foxglove/fox_probe.mjs.
add_executable(test_foxglove_protocol test_protocol.cpp)
target_link_libraries(test_foxglove_protocol PRIVATE berth_foxglove_lib GTest::gtest_main)
target_compile_options(test_foxglove_protocol PRIVATE ${BERTH_WARNINGS})
gtest_discover_tests(test_foxglove_protocol PROPERTIES LABELS "unit")

# Foxglove's own client and decoders (pinned, installed at test time into the build folder, as
# Npm.InstallMcapReaders does for the MCAP readers; a folder of its own so the two installs can
# run in parallel). Needs node + npm (launch_scripts/common.sh installs them) and the registry.
set(berth_npm_fox_dir ${CMAKE_BINARY_DIR}/npm-foxglove)
add_test(NAME Npm.InstallFoxgloveClient
         COMMAND sh -c "command -v npm >/dev/null || { echo 'npm (Node.js) is not installed: needed by FoxgloveBridge.*; launch_scripts/common.sh installs nodejs + npm when node is missing' >&2; exit 1; }; npm install --prefix ${berth_npm_fox_dir} --no-save --no-audit --no-fund @foxglove/ws-protocol@0.8.0 ws@8.23.2 @foxglove/rosmsg@5.0.5 @foxglove/rosmsg2-serialization@3.1.0")
set_tests_properties(Npm.InstallFoxgloveClient PROPERTIES LABELS "ros2" TIMEOUT 300 FIXTURES_SETUP berth_npm_foxglove)
find_program(BERTH_NODE node)
add_executable(test_foxglove_bridge test_bridge.cpp)
target_link_libraries(test_foxglove_bridge PRIVATE berth_test_harness berth_dds GTest::gtest_main)
target_compile_options(test_foxglove_bridge PRIVATE ${BERTH_WARNINGS})
target_compile_definitions(test_foxglove_bridge PRIVATE
  BERTH_NODE="${BERTH_NODE}"
  BERTH_NPM_FOX_MODULES="${berth_npm_fox_dir}/node_modules"
  BERTH_BRIDGE_CHECK="${CMAKE_CURRENT_SOURCE_DIR}/bridge_check.mjs"
  BERTH_FOX_PROBE="${CMAKE_CURRENT_SOURCE_DIR}/fox_probe.mjs"
  BERTH_LAYOUT="${CMAKE_SOURCE_DIR}/config/foxglove_layout.json")
add_dependencies(test_foxglove_bridge berth_foxglove berth_sim berth_perception berth_mppi)
gtest_discover_tests(test_foxglove_bridge PROPERTIES LABELS "ros2" TIMEOUT 600 FIXTURES_REQUIRED berth_npm_foxglove)
