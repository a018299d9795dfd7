# The capture reader (capture_reader.cpp) reads classic pcap files with libpcap. The fuzz-only
# configure does not look libpcap up at the top level, so it is found here when missing.
if(NOT TARGET PkgConfig::LIBPCAP)
  pkg_check_modules(LIBPCAP REQUIRED IMPORTED_TARGET GLOBAL libpcap)
endif()
target_link_libraries(palpa_transport PUBLIC PkgConfig::LIBPCAP)
