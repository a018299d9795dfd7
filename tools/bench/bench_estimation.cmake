# Estimation cost (issue 3): trace reading, each estimator at 10³, 10⁴, 10⁵ samples, estimate_trace,
# a 1 MB trace end to end, pose planning.
palpa_add_bench(NAME bench_estimation SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_estimation.cpp
  LIBS palpa_estimation)
if(TARGET bench_estimation)
  target_compile_definitions(bench_estimation PRIVATE PALPA_BENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
