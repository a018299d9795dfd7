# The realistic world's coverage of palpa's spreads (issue 19 item 3): the runs and their tally
# (coverage_runs.cpp, a library the coverage test links) and the coverage_table program (main.cpp).
palpa_add_component(NAME palpa_coverage DIR ${CMAKE_CURRENT_SOURCE_DIR} LINKS palpa_sim_world palpa_estimation)
add_executable(coverage_table main.cpp)
target_link_libraries(coverage_table PRIVATE palpa_coverage CLI11::CLI11 palpa_flags)
target_compile_definitions(coverage_table PRIVATE PALPA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
