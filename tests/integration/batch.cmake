# Episodes back to back in the same three processes (berth_sim --episodes, run_docking.sh
# --episodes, what monte_carlo.sh's local backend runs): each equals a fresh run with its seed,
# byte for byte; and bad episode files are refused by file, line and field.
find_program(BERTH_BATCH_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
set(batch_tool ${CMAKE_CURRENT_SOURCE_DIR}/check_episode_batch.py)
add_test(NAME EpisodeBatch.BackToBackEpisodesEqualFreshRuns
         COMMAND ${BERTH_BATCH_PYTHON3} ${batch_tool} equal ${CMAKE_BINARY_DIR}/test-output/batch_none none)
add_test(NAME EpisodeBatch.BackToBackEpisodesEqualFreshRunsUnderHarshRealism
         COMMAND ${BERTH_BATCH_PYTHON3} ${batch_tool} equal ${CMAKE_BINARY_DIR}/test-output/batch_harsh harsh)
add_test(NAME EpisodeBatch.RefusesBadEpisodeFilesByLine
         COMMAND ${BERTH_BATCH_PYTHON3} ${batch_tool} bad ${CMAKE_BINARY_DIR}/test-output/batch_bad)
set_tests_properties(EpisodeBatch.BackToBackEpisodesEqualFreshRuns
                     EpisodeBatch.BackToBackEpisodesEqualFreshRunsUnderHarshRealism
                     PROPERTIES LABELS "integration" TIMEOUT 300 ENVIRONMENT "BERTH_BUILD=${CMAKE_BINARY_DIR}")
set_tests_properties(EpisodeBatch.RefusesBadEpisodeFilesByLine
                     PROPERTIES LABELS "integration" TIMEOUT 60 ENVIRONMENT "BERTH_BUILD=${CMAKE_BINARY_DIR}")
# Long tests start first (a higher COST first; see tests/campaign/CMakeLists.txt).
set_tests_properties(EpisodeBatch.BackToBackEpisodesEqualFreshRuns
                     EpisodeBatch.BackToBackEpisodesEqualFreshRunsUnderHarshRealism PROPERTIES COST 1000)
