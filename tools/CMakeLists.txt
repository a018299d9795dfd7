add_subdirectory(palpactl)
add_subdirectory(sim)
add_subdirectory(bench)
add_subdirectory(coverage)
