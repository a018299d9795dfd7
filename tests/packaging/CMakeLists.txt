# The installed product: palpactl's completions and the man pages against the programs' --help
# (integration: they run the programs), and the Debian package itself (label package: built by
# the fixture packaging_build_deb with CPack, then checked by check_deb.sh; tools/test runs them in
# their own stage, `ctest -L package`).
if(PALPA_BUILD_TESTS AND TARGET palpactl)
  add_test(NAME packaging_completion_test
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/completion_test.sh $<TARGET_FILE:palpactl>
                   ${PROJECT_SOURCE_DIR}/packaging/completions)
  add_test(NAME packaging_man_test
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/man_test.sh ${PROJECT_SOURCE_DIR}/packaging/man
                   $<TARGET_FILE:palpad> $<TARGET_FILE:palpactl> $<TARGET_FILE:palpa-sim>)
  set_tests_properties(packaging_completion_test packaging_man_test PROPERTIES
                       LABELS integration TIMEOUT 60)
endif()
# The package of this build tree: CPack after the build (the whole tree must be built first:
# `cmake --build --preset release`, as tools/test does), then the checks on the .deb. Not in the
# sanitizer builds: their programs are not the product.
if(PALPA_BUILD_TESTS AND TARGET palpactl AND NOT PALPA_SANITIZE AND NOT PALPA_TSAN)
  add_test(NAME packaging_build_deb
           COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target package)
  set_tests_properties(packaging_build_deb PROPERTIES
                       LABELS package TIMEOUT 600 FIXTURES_SETUP palpa_deb RUN_SERIAL ON)
  add_test(NAME packaging_deb_test
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_deb.sh
                   ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${PROJECT_VERSION})
  set_tests_properties(packaging_deb_test PROPERTIES
                       LABELS package TIMEOUT 600 FIXTURES_REQUIRED palpa_deb)
endif()
