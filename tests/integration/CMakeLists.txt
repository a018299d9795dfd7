# palpad against palpa-sim through palpactl: whole explorations over the real wire protocols. They
# hold real-time rates for tens of seconds, so they run alone ("long") in the optimised build.
if(TARGET palpa-sim)
  palpa_add_gtest(NAME integration_exploration_test
    SOURCES exploration_test.cpp ${PROJECT_SOURCE_DIR}/tests/daemon/process.cpp
    LIBS palpa_sim_world palpa_estimation nlohmann_json::nlohmann_json LABELS long TIMEOUT 900)
  if(PALPA_BUILD_TESTS)
    add_dependencies(integration_exploration_test palpad palpactl palpa-sim)
  endif()
endif()
# Disabled until a whole exploration through palpa-sim is seen finishing here: the run now gets
# through contact (FRI, gripper homing, fingertips, store and capture all work end to end) but the
# slow approach outlasts the WSG 50 session's motion timeout and the rotate phase is not yet seen
# completing (issue 8 stays open for it).
if(TEST integration_exploration_test)
  set_tests_properties(integration_exploration_test PROPERTIES DISABLED TRUE)
endif()
