# Several hosts (label `reliability`): components in separate network namespaces over a veth
# pair, discovery through a Fast DDS discovery server and through multicast. Needs root; skips
# with a message otherwise. The two tests create their own namespaces: run them one at a time.
add_executable(test_netns test_netns.cpp)
target_link_libraries(test_netns PRIVATE berth_test_harness GTest::gtest_main)
target_compile_options(test_netns PRIVATE ${BERTH_WARNINGS})
add_dependencies(test_netns berth_sim berth_perception berth_mppi)
gtest_discover_tests(test_netns PROPERTIES LABELS "reliability;netns" TIMEOUT 300 RUN_SERIAL TRUE)
