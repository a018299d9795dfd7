# Fingertip processing cost (issue 5): frames through bytes → volts → de-bias → calibration → wrench,
# linear and network, and two live lock-step sessions at 500 Hz against the emulator.
palpa_add_bench(NAME bench_tactile SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_tactile.cpp
  LIBS palpa_sim_tactile)
if(TARGET bench_tactile)
  target_compile_definitions(bench_tactile PRIVATE PALPA_BENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
