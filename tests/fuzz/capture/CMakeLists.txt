# The capture reader (capture/reader.cpp, with the frame parser it uses), compiled
# here directly with libpcap, seeded with a palpa two-interface pcapng and tcpdump-style classic pcap
# files (Ethernet and Linux cooked, TCP and UDP; corpus/).
palpa_add_fuzzer(NAME capture_reader_fuzz
  SOURCES capture_reader_fuzz.cpp
          ${PROJECT_SOURCE_DIR}/capture/reader.cpp
          ${PROJECT_SOURCE_DIR}/capture/packet.cpp
  LIBS palpa_common PkgConfig::LIBPCAP
  CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus
  RUNS 50000)
if(TARGET capture_reader_fuzz)
  target_include_directories(capture_reader_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
endif()
