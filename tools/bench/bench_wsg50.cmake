# WSG 50: frames decoded per second, and request/response round trips against the emulator beside a
# plain TCP echo of the same request size in the same run (the ratio is printed at the end).
palpa_add_bench(NAME bench_wsg50 SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_wsg50.cpp LIBS palpa_sim_wsg50)
