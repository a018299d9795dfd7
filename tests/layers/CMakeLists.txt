# The link-edge check (tools/check_layers) on hand-written graphs: it fails on a forbidden edge and
# names it, it passes a clean graph. tools/test runs it on the real build.
if(PALPA_BUILD_TESTS)
  add_test(NAME check_layers_test
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_layers_test.sh ${PROJECT_SOURCE_DIR}/tools/check_layers
                   ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(check_layers_test PROPERTIES LABELS unit TIMEOUT 60)
endif()
