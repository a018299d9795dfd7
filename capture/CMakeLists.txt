# Captures (docs/capture.md): the format, the pcapng writer, the reader, the recorder, the run
# capture's gate and the replay endpoints. It links the drivers (their sessions run over its replay
# endpoints, their frame-boundary detectors drive the gate); the drivers never link it.
# The reader reads classic pcap files with libpcap. The fuzz-only configure does not look libpcap
# up at the top level (cmake/PalpaDependencies.cmake), so it is found here when missing: the
# capture reader's fuzzer needs it.
if(NOT TARGET PkgConfig::LIBPCAP)
  pkg_check_modules(LIBPCAP REQUIRED IMPORTED_TARGET GLOBAL libpcap)
endif()
palpa_add_component(NAME palpa_capture DIR ${CMAKE_CURRENT_SOURCE_DIR}
  LINKS palpa_common palpa_drivers PkgConfig::LIBPCAP Threads::Threads)
