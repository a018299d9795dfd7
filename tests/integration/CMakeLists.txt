# palpad against palpa-sim through palpactl: whole explorations over the real wire protocols. They
# hold real-time rates for minutes, so they run alone ("long") in the optimised build.
if(TARGET palpa-sim)
  palpa_add_gtest(NAME integration_exploration_test
    SOURCES exploration_test.cpp ${PROJECT_SOURCE_DIR}/tests/daemon/process.cpp
    LIBS palpa_estimation nlohmann_json::nlohmann_json yaml-cpp SQLite::SQLite3 Threads::Threads
    KIND integration LONG TIMEOUT 2400)
  if(PALPA_BUILD_TESTS)
    add_dependencies(integration_exploration_test palpad palpactl palpa-sim)
  endif()
endif()
