palpa_add_gtest(NAME common_result_test SOURCES result_test.cpp LIBS palpa_common)
