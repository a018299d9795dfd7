# palpad against palpa-sim through palpactl: whole explorations over the real wire protocols.
# exploration_test holds one real-time rate (late FRI answers) among its lockstep runs, so it runs
# alone ("long") in the optimised build.
if(TARGET palpa-sim)
  palpa_add_gtest(NAME integration_exploration_test
    SOURCES exploration_test.cpp ${PROJECT_SOURCE_DIR}/tests/daemon/process.cpp
    LIBS palpa_estimation nlohmann_json::nlohmann_json yaml-cpp SQLite::SQLite3 Threads::Threads
    KIND integration LONG TIMEOUT 2400)
  # Two lockstep runs of a whole exploration held against each other to the last bit, about 40 s
  # ("long").
  palpa_add_gtest(NAME integration_lockstep_repeat_test
    SOURCES lockstep_repeat_test.cpp ${PROJECT_SOURCE_DIR}/tests/daemon/process.cpp
    LIBS palpa_estimation nlohmann_json::nlohmann_json Threads::Threads
    KIND integration LONG TIMEOUT 1800)
  # A working day on one cell (issue 17 item 6): one palpa-sim and one palpad, a pad calibration,
  # twelve objects swapped by the operator's hands, cables unplugged and back, a drop; lockstep,
  # about a minute ("long": it runs beside nothing else).
  palpa_add_gtest(NAME integration_day_test
    SOURCES day_test.cpp ${PROJECT_SOURCE_DIR}/tests/daemon/process.cpp
    LIBS palpa_estimation nlohmann_json::nlohmann_json yaml-cpp Threads::Threads
    KIND integration LONG TIMEOUT 1200)
  # Every catalog object explores to finished at seeds 1-5 (issue 17 item 4): 85 lockstep runs,
  # three at a time, a few minutes ("long").
  palpa_add_gtest(NAME integration_catalog_sweep_test
    SOURCES catalog_sweep_test.cpp ${PROJECT_SOURCE_DIR}/tests/daemon/process.cpp
    LIBS palpa_estimation nlohmann_json::nlohmann_json yaml-cpp Threads::Threads
    KIND integration LONG TIMEOUT 1200)
  # palpad on every link palpa-sim serves: fingertips through the gripper's script and on ptys,
  # the gripper over UDP and on a pty; lockstep, the ptys at most 8x real time: "long".
  palpa_add_gtest(NAME integration_transports_test
    SOURCES transports_test.cpp ${PROJECT_SOURCE_DIR}/tests/daemon/process.cpp
    LIBS palpa_estimation nlohmann_json::nlohmann_json Threads::Threads
    KIND integration LONG TIMEOUT 900)
  if(PALPA_BUILD_TESTS)
    add_dependencies(integration_catalog_sweep_test palpad palpactl palpa-sim)
    add_dependencies(integration_transports_test palpad palpactl palpa-sim)
    add_dependencies(integration_exploration_test palpad palpactl palpa-sim)
    add_dependencies(integration_day_test palpad palpactl palpa-sim)
    add_dependencies(integration_lockstep_repeat_test palpad palpactl palpa-sim)
  endif()
endif()
