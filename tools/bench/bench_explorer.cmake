# Explorer::start() and construction: the io thread's work at a run's start (the samples' storage,
# the motion planning), with --mlockall as palpad runs.
palpa_add_bench(NAME bench_explorer SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_explorer.cpp
  LIBS palpa_daemon)
