# Replay (issue 10): captures made in the tests with the recorder from the real sessions against the
# emulators, replayed through the same sessions over drivers/transport's replay endpoints.
palpa_add_gtest(NAME replay_test
  SOURCES replay_test.cpp ${PROJECT_SOURCE_DIR}/daemon/capture/recorder.cpp
  LIBS palpa_sim_wsg50 palpa_sim_tactile palpa_fri Threads::Threads
  TIMEOUT 120)
