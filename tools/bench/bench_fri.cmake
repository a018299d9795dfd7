# FRI reply latency beside a plain UDP echo (a plain program printing figures; see bench_fri.cpp).
palpa_add_bench(NAME bench_fri SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_fri.cpp LIBS palpa_sim_fri)
