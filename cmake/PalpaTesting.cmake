# Helpers so that a test folder's CMakeLists.txt is a list of declarations.
set(PALPA_TEST_DATA_DIR "${PROJECT_SOURCE_DIR}/tests/data")

# Test labels say what a test is (ctest -L / -LE select by them):
#   unit         code of one layer in the test's process (emulators included); the default
#   integration  palpa's programs as processes: palpad, palpactl or palpa-sim started by the test
#                (palpad against palpa-sim or an emulator, --check-config, --replay, systemd units)
#   long         added to either kind: holds a real-time rate for many seconds or minutes, so
#                tools/test runs these alone, after the others (`ctest -LE long`, then
#                `ctest -j1 -L long`)
#   fuzz         a libFuzzer target's short run (palpa_add_fuzzer; the clang fuzz preset only)
#   threads      added to either kind: the test starts threads, or palpad (the store's worker, the
#                capture recorder, palpad's io / worker / logging threads); the tsan preset runs
#                these under ThreadSanitizer. They are named in PALPA_THREAD_TESTS below, and the
#                target palpa_thread_tests builds them (and, by their dependencies, the programs
#                they start) without the rest.
#
set(PALPA_THREAD_TESTS
  common_worker_thread_test          # palpa::WorkerThread alone
  common_mpsc_queue_test             # palpa::MpscQueue, four producers and a consumer
  common_io_inbox_test               # palpa::IoInbox: posts from three threads to the io thread
  store_test store_crash_test        # the store and its writer
  capture_test                       # the capture recorder's thread
  daemon_palpad_test                 # palpad end to end: socket, signals, palpactl
  daemon_api_socket_thread_test      # the API server's socket thread beside the io thread
  palpactl_rpc_client_test           # palpactl's client against the in-process API server
  explorer_palpad_plan_warnings_test # palpad against palpa-sim: an exploration, the run controller,
                                     # its worker, the store and the capture of a run
)
if(PALPA_BUILD_TESTS AND NOT TARGET palpa_thread_tests)
  add_custom_target(palpa_thread_tests)
endif()

# palpa_add_gtest(NAME name SOURCES a.cpp ... LIBS lib ... [KIND unit|integration] [LONG] [TIMEOUT s])
function(palpa_add_gtest)
  cmake_parse_arguments(T "LONG" "NAME;TIMEOUT;KIND" "SOURCES;LIBS" ${ARGN})
  if(NOT PALPA_BUILD_TESTS)
    return()
  endif()
  if(NOT T_KIND)
    set(T_KIND unit)
  endif()
  if(NOT T_KIND MATCHES "^(unit|integration)$")
    message(FATAL_ERROR "palpa_add_gtest(${T_NAME}): KIND is unit or integration, not ${T_KIND}")
  endif()
  if(T_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "palpa_add_gtest(${T_NAME}): unknown arguments ${T_UNPARSED_ARGUMENTS}")
  endif()
  set(labels ${T_KIND})
  if(T_LONG)
    list(APPEND labels long)
  endif()
  if(T_NAME IN_LIST PALPA_THREAD_TESTS)
    list(APPEND labels threads)
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gmock GTest::gtest_main palpa_flags)
  target_compile_definitions(${T_NAME} PRIVATE
    PALPA_TEST_DATA_DIR="${PALPA_TEST_DATA_DIR}" PALPA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    PALPA_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_test(NAME ${T_NAME} COMMAND ${T_NAME})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set_tests_properties(${T_NAME} PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "${labels}")
  if(T_NAME IN_LIST PALPA_THREAD_TESTS)
    add_dependencies(palpa_thread_tests ${T_NAME})
  endif()
endfunction()

# palpa_add_fuzzer(NAME name SOURCES a.cpp ... LIBS ... [CORPUS dir] [RUNS n] [MAX_LEN bytes])
# Built only in the clang fuzz preset; registered in ctest as a short run seeded from CORPUS, with
# inputs of at most MAX_LEN bytes (4096 unless told: file readers whose real inputs are longer).
function(palpa_add_fuzzer)
  cmake_parse_arguments(F "" "NAME;CORPUS;RUNS;MAX_LEN" "SOURCES;LIBS" ${ARGN})
  if(NOT PALPA_BUILD_FUZZ)
    return()
  endif()
  if(NOT F_RUNS)
    set(F_RUNS 200000)
  endif()
  if(NOT F_MAX_LEN)
    set(F_MAX_LEN 4096)
  endif()
  add_executable(${F_NAME} ${F_SOURCES})
  target_compile_options(${F_NAME} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${F_NAME} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${F_NAME} PRIVATE ${F_LIBS} palpa_flags)
  # libFuzzer writes new inputs into the first corpus folder: keep the seeds read-only.
  set(work "${CMAKE_CURRENT_BINARY_DIR}/${F_NAME}_corpus")
  file(MAKE_DIRECTORY "${work}")
  add_test(NAME ${F_NAME} COMMAND ${F_NAME} -runs=${F_RUNS} -max_len=${F_MAX_LEN} "${work}" ${F_CORPUS})
  set_tests_properties(${F_NAME} PROPERTIES TIMEOUT 600 LABELS "fuzz")
  add_dependencies(palpa_fuzzers ${F_NAME})
endfunction()

# palpa_add_bench(NAME name SOURCES ... LIBS ...): Google Benchmark programs; not run by ctest
# (timing is measured, never asserted), but a smoke run with a minimal time checks they work.
function(palpa_add_bench)
  cmake_parse_arguments(B "" "NAME" "SOURCES;LIBS" ${ARGN})
  if(NOT PALPA_BUILD_BENCH OR PALPA_FUZZ_ONLY)
    return()
  endif()
  add_executable(${B_NAME} ${B_SOURCES})
  target_link_libraries(${B_NAME} PRIVATE ${B_LIBS} benchmark::benchmark palpa_flags)
  set_target_properties(${B_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bench")
endfunction()

if(PALPA_BUILD_FUZZ AND NOT TARGET palpa_fuzzers)
  add_custom_target(palpa_fuzzers)
endif()
