# Benchmarks: figures are printed, never asserted. Each bench_*.cmake declares its programs.
file(GLOB palpa_bench_parts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part IN LISTS palpa_bench_parts)
  include(${part})
endforeach()
