# The WSG 50 stream parser and decoders (drivers/wsg50), seeded with the example frames of
# protocols.md §1.2.2 (corpus/, one frame per file; the first byte is the fuzzer's own control byte).
palpa_add_fuzzer(NAME wsg50_stream_fuzz
  SOURCES stream_parser_fuzz.cpp
          ${PROJECT_SOURCE_DIR}/drivers/wsg50/crc.cpp
          ${PROJECT_SOURCE_DIR}/drivers/wsg50/frame.cpp
          ${PROJECT_SOURCE_DIR}/drivers/wsg50/messages.cpp
          ${PROJECT_SOURCE_DIR}/drivers/wsg50/status.cpp
  LIBS palpa_common
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus
  RUNS 50000)  # about 20 s under ASan + UBSan
if(TARGET wsg50_stream_fuzz)
  target_include_directories(wsg50_stream_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
endif()
