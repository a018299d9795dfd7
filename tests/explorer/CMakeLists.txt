# The explorer against palpa-sim's world in process. The explorer's own sources and the harness
# are compiled once into a test library, so that these tests do not link (and wait for) the whole
# daemon.
if(NOT PALPA_BUILD_TESTS)
  return()
endif()
add_library(palpa_explorer_test_support STATIC
  ${PROJECT_SOURCE_DIR}/daemon/explorer/explorer.cpp
  ${PROJECT_SOURCE_DIR}/daemon/explorer/motion.cpp
  ${PROJECT_SOURCE_DIR}/daemon/explorer/options_from_config.cpp
  sim_harness.cpp)
target_include_directories(palpa_explorer_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(palpa_explorer_test_support PUBLIC palpa_estimation palpa_sim_world GTest::gtest
  PRIVATE palpa_flags)
target_compile_definitions(palpa_explorer_test_support PRIVATE PALPA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

palpa_add_gtest(NAME explorer_full_run_test SOURCES full_run_test.cpp LIBS palpa_explorer_test_support)
palpa_add_gtest(NAME explorer_abort_rotate_test SOURCES abort_rotate_test.cpp LIBS palpa_explorer_test_support)
palpa_add_gtest(NAME explorer_abort_test SOURCES abort_test.cpp LIBS palpa_explorer_test_support)
palpa_add_gtest(NAME explorer_alloc_test SOURCES alloc_test.cpp ${PROJECT_SOURCE_DIR}/tests/common/counting_new.cpp LIBS palpa_explorer_test_support)
