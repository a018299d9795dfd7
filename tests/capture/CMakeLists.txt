# The capture layer (capture/): the writer and reader, the recorder's cycle path without allocation,
# and the run capture's gate over the drivers' frame-boundary detectors.
palpa_add_gtest(NAME capture_test SOURCES capture_test.cpp LIBS palpa_capture)
palpa_add_gtest(NAME capture_alloc_test SOURCES alloc_test.cpp ${PROJECT_SOURCE_DIR}/tests/common/counting_new.cpp
  LIBS palpa_capture)
palpa_add_gtest(NAME capture_gate_test SOURCES gate_test.cpp LIBS palpa_capture)
if(TARGET capture_alloc_test)
  target_include_directories(capture_alloc_test PRIVATE ${PROJECT_SOURCE_DIR})
endif()
