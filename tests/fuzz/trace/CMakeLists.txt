# The trace reader (estimation/trace.cpp, palpa-trace v1: docs/trace-v1.md), compiled here
# directly; seeded with excerpts of the shared traces (../shared/data/traces: the header and
# the first lines, a contact-to-squeeze stretch, the events of a whole run; corpus/).
palpa_add_fuzzer(NAME trace_reader_fuzz
  SOURCES trace_reader_fuzz.cpp ${PROJECT_SOURCE_DIR}/estimation/trace.cpp
  LIBS palpa_common Eigen3::Eigen nlohmann_json::nlohmann_json
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus
  RUNS 3000  # short: tools/test's budget; the 10^6-run checks are by hand
  MAX_LEN 16384)
if(TARGET trace_reader_fuzz)
  target_include_directories(trace_reader_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
endif()
