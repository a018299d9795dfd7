# Replay (issue 10): captures made in the tests with the recorder from the real sessions against the
# emulators, replayed through the same sessions over capture/'s replay endpoints.
palpa_add_gtest(NAME replay_test
  SOURCES replay_test.cpp
  LIBS palpa_capture palpa_sim_wsg50 palpa_sim_tactile palpa_fri Threads::Threads
  TIMEOUT 120)

# palpad --replay end to end on the captures tools/make_test_captures recorded with palpa-sim
# (tests/data/captures/), and tshark's view of one (skipped where tshark is absent).
palpa_add_gtest(NAME palpad_replay_test
  SOURCES palpad_replay_test.cpp
  LIBS palpa_common nlohmann_json::nlohmann_json
  KIND integration TIMEOUT 300)
# The fuzz-only configure has neither the test nor palpad.
if(TARGET palpad_replay_test AND TARGET palpad)
  add_dependencies(palpad_replay_test palpad)
endif()

# palpad --replay of fingertips on a tty: one short run recorded live with both fingertips on
# palpa-sim's pseudo-terminals (serial records), replayed, the recorded outcome expected. A live
# run with palpa-sim: alone ("long").
if(PALPA_BUILD_TESTS AND TARGET palpad AND TARGET palpa-sim AND TARGET palpactl)
  add_test(NAME palpad_serial_replay
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/serial_fingers_replay.sh $<TARGET_FILE:palpa-sim>
                   $<TARGET_FILE:palpad> $<TARGET_FILE:palpactl>)
  set_tests_properties(palpad_serial_replay PROPERTIES LABELS "integration;long" TIMEOUT 300)
endif()

