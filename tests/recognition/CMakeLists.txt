palpa_add_gtest(NAME recognition_test SOURCES recognition_test.cpp model_file_test.cpp
  LIBS palpa_estimation)
