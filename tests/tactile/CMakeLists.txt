# Fingertip sensors (issue 5): the serial line they use, codec, calibration, sessions, emulator.
palpa_add_gtest(NAME tactile_serial_line_test SOURCES serial_line_test.cpp LIBS palpa_transport)
palpa_add_gtest(NAME tactile_codec_test SOURCES codec_test.cpp frame_boundary_test.cpp LIBS palpa_tactile)
palpa_add_gtest(NAME tactile_filter_bias_test SOURCES filter_bias_test.cpp LIBS palpa_tactile)
palpa_add_gtest(NAME tactile_calibration_test SOURCES calibration_test.cpp ${PROJECT_SOURCE_DIR}/tests/common/counting_new.cpp LIBS palpa_tactile)
palpa_add_gtest(NAME tactile_session_test SOURCES session_test.cpp LIBS palpa_sim_tactile TIMEOUT 120)
palpa_add_gtest(NAME tactile_end_to_end_test SOURCES end_to_end_test.cpp LIBS palpa_sim_tactile LONG TIMEOUT 180)
# The logic filter's threshold for links slower than 500 Hz (fingertips through the WSG script).
palpa_add_gtest(NAME tactile_logic_filter_rate_test SOURCES logic_filter_rate_test.cpp LIBS palpa_tactile)
