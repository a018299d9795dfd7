palpa_add_gtest(NAME wsg50_codec_test SOURCES codec_test.cpp stream_test.cpp LIBS palpa_wsg50)
