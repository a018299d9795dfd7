palpa_add_gtest(NAME sim_world_test
  SOURCES catalog_test.cpp contact_test.cpp slide_friction_test.cpp world_test.cpp adapter_test.cpp trace_recorder_test.cpp
  LIBS palpa_sim_world)
