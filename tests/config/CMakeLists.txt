# The configuration schema (config/): every key read and written, ranges, errors with their path.
palpa_add_gtest(NAME config_test SOURCES config_test.cpp LIBS palpa_config)
