# The store's sources are compiled in directly (they are also part of palpa_daemon) so these tests
# build without the rest of the daemon.
file(GLOB palpa_store_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/daemon/store/*.cpp)
set(palpa_store_libs palpa_estimation SQLite::SQLite3 nlohmann_json::nlohmann_json Threads::Threads)

palpa_add_gtest(NAME store_test SOURCES store_test.cpp ${palpa_store_sources} LIBS ${palpa_store_libs})

# store_crash_test kills this writer with SIGKILL at random moments and checks the database after.
if(PALPA_BUILD_TESTS)
  add_executable(store_crash_writer crash_writer.cpp ${palpa_store_sources})
  target_link_libraries(store_crash_writer PRIVATE ${palpa_store_libs} palpa_flags)
endif()
palpa_add_gtest(NAME store_crash_test SOURCES crash_test.cpp ${palpa_store_sources} LIBS ${palpa_store_libs})
if(PALPA_BUILD_TESTS)
  add_dependencies(store_crash_test store_crash_writer)
  target_compile_definitions(store_crash_test PRIVATE
    PALPA_STORE_CRASH_WRITER="$<TARGET_FILE:store_crash_writer>")
endif()
palpa_add_gtest(NAME store_alloc_test SOURCES alloc_test.cpp ${PROJECT_SOURCE_DIR}/tests/common/counting_new.cpp ${palpa_store_sources} LIBS ${palpa_store_libs})
