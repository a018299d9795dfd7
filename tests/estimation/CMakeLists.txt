palpa_add_gtest(NAME estimation_unit_test
  SOURCES trace_test.cpp kinematics_test.cpp frames_test.cpp estimate_json_test.cpp
  LIBS palpa_estimation)
palpa_add_gtest(NAME estimation_traces_test SOURCES traces_test.cpp LIBS palpa_estimation)
palpa_add_gtest(NAME estimation_pose_planner_test SOURCES pose_planner_test.cpp LIBS palpa_estimation)
palpa_add_gtest(NAME estimation_montecarlo_test SOURCES montecarlo_test.cpp LIBS palpa_estimation)
