# The capture sources are compiled in directly (the recorder is part of palpa_daemon, the reader and
# the frame code of palpa_transport) so these tests build without the rest of the daemon.
file(GLOB palpa_capture_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/daemon/capture/*.cpp
     ${PROJECT_SOURCE_DIR}/drivers/transport/capture_*.cpp)
# link_end.cpp maps the error that ended a device link to a LinkEnd (Asio error codes): tested in
# tests/replay.
list(FILTER palpa_capture_sources EXCLUDE REGEX "/link_end\\.cpp$")
set(palpa_capture_libs palpa_common PkgConfig::LIBPCAP Threads::Threads)

palpa_add_gtest(NAME capture_test SOURCES capture_test.cpp ${palpa_capture_sources} LIBS ${palpa_capture_libs})
palpa_add_gtest(NAME capture_alloc_test SOURCES alloc_test.cpp ${PROJECT_SOURCE_DIR}/tests/common/counting_new.cpp ${palpa_capture_sources} LIBS ${palpa_capture_libs})
if(PALPA_BUILD_TESTS)
  target_include_directories(capture_test PRIVATE ${PROJECT_SOURCE_DIR})
  target_include_directories(capture_alloc_test PRIVATE ${PROJECT_SOURCE_DIR})
endif()
