palpa_add_gtest(NAME common_result_test SOURCES result_test.cpp LIBS palpa_common)
palpa_add_gtest(NAME common_byte_order_test SOURCES byte_order_test.cpp LIBS palpa_common)
palpa_add_gtest(NAME common_worker_thread_test SOURCES worker_thread_test.cpp LIBS palpa_common Threads::Threads)
palpa_add_gtest(NAME common_sha256_test SOURCES sha256_test.cpp LIBS palpa_common)
