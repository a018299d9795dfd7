# palpactl: one file per command (cmd_*.cpp), each registering itself with the command table.
file(GLOB palpactl_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(palpactl ${palpactl_sources})
target_link_libraries(palpactl PRIVATE palpa_config palpa_store palpa_estimation CLI11::CLI11 nlohmann_json::nlohmann_json)
