# palpa-sim's --speed against clients like palpad's (a plain program printing figures; bench_sim.cpp).
palpa_add_bench(NAME bench_sim SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_sim.cpp
  LIBS palpa_wsg50 palpa_tactile palpa_fri nlohmann_json::nlohmann_json)
if(TARGET bench_sim)
  target_compile_definitions(bench_sim PRIVATE PALPA_BINARY_DIR="${PROJECT_BINARY_DIR}" PALPA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(TARGET palpa-sim)
    add_dependencies(bench_sim palpa-sim)
  endif()
endif()
