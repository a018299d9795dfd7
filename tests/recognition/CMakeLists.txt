palpa_add_gtest(NAME recognition_test SOURCES recognition_test.cpp model_file_test.cpp forest_test.cpp
  recognition_json_test.cpp
  LIBS palpa_estimation)
# The recognition traces through the estimators (tests/data/traces/recognition).
palpa_add_gtest(NAME recognition_traces_test SOURCES traces_test.cpp LIBS palpa_estimation)
