# Campaign tests (label integration): monte_carlo.sh's local and Slurm backends, each test on a
# private single-node Slurm it starts and stops itself (slurm_node.sh: munged, slurmctld, slurmd,
# a generated slurm.conf, free ports, state in a temporary folder). Exit 77 = skipped: Slurm
# cannot start on this machine (never in CI, where that fails). test_campaign.py says what each
# checks.
find_program(BERTH_CAMPAIGN_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
set(campaign_tool ${CMAKE_CURRENT_SOURCE_DIR}/test_campaign.py)
add_test(NAME Campaign.SlurmBackendEqualsLocal
         COMMAND ${BERTH_CAMPAIGN_PYTHON3} ${campaign_tool} slurm-equals-local ${CMAKE_BINARY_DIR})
add_test(NAME Campaign.BadInputKilledTasksAndResume
         COMMAND ${BERTH_CAMPAIGN_PYTHON3} ${campaign_tool} bad-input ${CMAKE_BINARY_DIR})
add_test(NAME Campaign.SweepOnSlurm
         COMMAND ${BERTH_CAMPAIGN_PYTHON3} ${campaign_tool} sweep ${CMAKE_BINARY_DIR})
add_test(NAME Campaign.InterruptedLocalCampaignLeavesNoProcess
         COMMAND ${BERTH_CAMPAIGN_PYTHON3} ${campaign_tool} local-interrupt ${CMAKE_BINARY_DIR})
set_tests_properties(Campaign.InterruptedLocalCampaignLeavesNoProcess PROPERTIES LABELS "integration" TIMEOUT 120)
# 6 + 6 + 6 episodes (three regions), two at a time: ~50 s alone on 2 cores.
set_tests_properties(Campaign.SlurmBackendEqualsLocal PROPERTIES LABELS "integration" TIMEOUT 300 SKIP_RETURN_CODE 77)
set_tests_properties(Campaign.BadInputKilledTasksAndResume Campaign.SweepOnSlurm
                     PROPERTIES LABELS "integration" TIMEOUT 240 SKIP_RETURN_CODE 77)
# The longest tests start first (ctest runs a higher COST first; a fresh build has no timings
# yet): registered last, they used to run alone at the end of the 2-core CI's test stage.
set_tests_properties(Campaign.SlurmBackendEqualsLocal Campaign.BadInputKilledTasksAndResume Campaign.SweepOnSlurm
                     PROPERTIES COST 1000)
