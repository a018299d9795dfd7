palpa_add_gtest(NAME wsg50_codec_test SOURCES codec_test.cpp stream_test.cpp frame_boundary_test.cpp LIBS palpa_wsg50)
palpa_add_gtest(NAME wsg50_emulator_test SOURCES emulator_test.cpp LIBS palpa_sim_wsg50)
# Holds the one long test the issue asks for: a 100 Hz auto-update stream for 10 s.
palpa_add_gtest(NAME wsg50_session_test SOURCES session_test.cpp LIBS palpa_sim_wsg50 TIMEOUT 120)
# The session's gripper limits (force limit, soft limits) against the emulator.
palpa_add_gtest(NAME wsg50_limits_test SOURCES limits_test.cpp LIBS palpa_sim_wsg50)
# Both fingertips through the gripper's script: the two-port layout, the session's delivery per
# port, the emulator's answers at the script's pace on a stepped clock.
palpa_add_gtest(NAME wsg50_script_ports_test SOURCES script_ports_test.cpp LIBS palpa_sim_wsg50)
