palpa_add_gtest(NAME fri_codec_test SOURCES codec_test.cpp LIBS palpa_fri)
palpa_add_gtest(NAME fri_command_guard_test SOURCES command_guard_test.cpp LIBS palpa_fri)
palpa_add_gtest(NAME fri_session_test SOURCES session_test.cpp LIBS palpa_fri)
palpa_add_gtest(NAME fri_alloc_test SOURCES alloc_test.cpp ${PROJECT_SOURCE_DIR}/tests/common/counting_new.cpp LIBS palpa_fri)
palpa_add_gtest(NAME fri_quality_rating_test SOURCES quality_rating_test.cpp LIBS palpa_fri)
palpa_add_gtest(NAME fri_emulator_test SOURCES emulator_test.cpp LIBS palpa_sim_fri)
# The issue's 60 s run at 1 kHz, then a client made late on purpose: the one long test (run alone,
# `ctest -j1 -L long`). Its threads run SCHED_FIFO where allowed (see the test's header comment).
palpa_add_gtest(NAME fri_emulator_long_test SOURCES emulator_long_test.cpp LIBS palpa_sim_fri LONG TIMEOUT 240)
palpa_add_gtest(NAME fri_adversarial_test SOURCES adversarial_test.cpp LIBS palpa_fri)
