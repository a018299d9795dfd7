palpa_add_gtest(NAME estimation_unit_test
  SOURCES trace_test.cpp frames_test.cpp estimate_json_test.cpp levenberg_marquardt_test.cpp
  LIBS palpa_estimation)
palpa_add_gtest(NAME estimation_traces_test SOURCES traces_test.cpp LIBS palpa_estimation)
# Which rotate poses a trace holds (the thesis's or palpa's), on synthetic and the shared traces.
palpa_add_gtest(NAME estimation_pose_set_test SOURCES pose_set_test.cpp LIBS palpa_estimation)
palpa_add_gtest(NAME estimation_pose_planner_test SOURCES pose_planner_test.cpp LIBS palpa_estimation)
palpa_add_gtest(NAME estimation_montecarlo_test SOURCES montecarlo_test.cpp LIBS palpa_estimation)
# Not a test: prints the palpa-vs-thesis table of docs/estimation.md from a folder of traces.
if(PALPA_BUILD_TESTS)
  add_executable(estimation_compare_table compare_table.cpp)
  target_link_libraries(estimation_compare_table PRIVATE palpa_estimation palpa_flags)
endif()
# The contact's hysteresis and creep taken out of the squeeze, on steps simulated at 1 ms.
palpa_add_gtest(NAME estimation_stiffness_contact_test SOURCES stiffness_contact_test.cpp
  LIBS palpa_estimation)
