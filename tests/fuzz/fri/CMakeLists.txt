# The FRI codec is compiled here directly, with the nanopb-generated structures (palpa_fri_pb) and
# the nanopb library, without the Asio session.
palpa_add_fuzzer(NAME fuzz_fri_monitoring
  SOURCES fuzz_monitoring.cpp ${PROJECT_SOURCE_DIR}/drivers/fri/codec.cpp
  LIBS palpa_fri_pb palpa_common
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
if(TARGET fuzz_fri_monitoring)
  target_include_directories(fuzz_fri_monitoring PRIVATE ${PROJECT_SOURCE_DIR})
endif()
