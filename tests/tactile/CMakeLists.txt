# Fingertip sensors (issue 5): the serial line they use, codec, calibration, sessions, emulator.
palpa_add_gtest(NAME tactile_serial_line_test SOURCES serial_line_test.cpp LIBS palpa_transport)
