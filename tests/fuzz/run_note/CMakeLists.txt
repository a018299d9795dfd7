# The run note and the recorded result of a capture (daemon/cell/run_note.cpp: find_run_note,
# find_recorded_result, compare_recorded_result), compiled here directly without the daemon;
# seeded with the comments of the test captures (tests/data/captures/*.pcapng; corpus/, one file per
# capture: its comments, each a flag byte and the text, separated by NUL bytes).
palpa_add_fuzzer(NAME run_note_fuzz
  SOURCES run_note_fuzz.cpp ${PROJECT_SOURCE_DIR}/daemon/cell/run_note.cpp
          ${PROJECT_SOURCE_DIR}/capture/pcapng.cpp
  LIBS palpa_asio Eigen3::Eigen nlohmann_json::nlohmann_json
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus
  RUNS 5000)  # short: tools/test's budget; the 10^6-run checks are by hand
if(TARGET run_note_fuzz)
  target_include_directories(run_note_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
endif()
