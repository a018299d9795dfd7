# The explorer against palpa-sim's world in process. The explorer's own sources are compiled in so
# that these tests do not link (and wait for) the whole daemon.
set(palpa_explorer_sources
  ${PROJECT_SOURCE_DIR}/daemon/explorer/explorer.cpp
  ${PROJECT_SOURCE_DIR}/daemon/explorer/motion.cpp
  ${PROJECT_SOURCE_DIR}/daemon/explorer/options_from_config.cpp
  sim_harness.cpp)
palpa_add_gtest(NAME explorer_full_run_test SOURCES full_run_test.cpp ${palpa_explorer_sources}
  LIBS palpa_estimation palpa_sim_world)
