# The run store (store/, palpa_store) alone, without the daemon.
palpa_add_gtest(NAME store_test SOURCES store_test.cpp LIBS palpa_store)

# store_crash_test kills this writer with SIGKILL at random moments and checks the database after.
if(PALPA_BUILD_TESTS)
  add_executable(store_crash_writer crash_writer.cpp)
  target_link_libraries(store_crash_writer PRIVATE palpa_store palpa_flags)
endif()
palpa_add_gtest(NAME store_crash_test SOURCES crash_test.cpp LIBS palpa_store)
if(PALPA_BUILD_TESTS)
  add_dependencies(store_crash_test store_crash_writer)
  target_compile_definitions(store_crash_test PRIVATE
    PALPA_STORE_CRASH_WRITER="$<TARGET_FILE:store_crash_writer>")
endif()
palpa_add_gtest(NAME store_alloc_test SOURCES alloc_test.cpp ${PROJECT_SOURCE_DIR}/tests/common/counting_new.cpp LIBS palpa_store)
