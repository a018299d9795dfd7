# palpa-sim: one physical world (world/) behind one emulator per device (wsg50/, tactile/, fri/),
# each emulator a component that builds and tests alone; operator/ the operator's hands and their
# control socket; main.cpp is the palpa-sim program.
palpa_add_component(NAME palpa_sim_wsg50 DIR ${CMAKE_CURRENT_SOURCE_DIR}/wsg50 LINKS palpa_wsg50)
palpa_add_component(NAME palpa_sim_tactile DIR ${CMAKE_CURRENT_SOURCE_DIR}/tactile LINKS palpa_tactile)
palpa_add_component(NAME palpa_sim_fri DIR ${CMAKE_CURRENT_SOURCE_DIR}/fri LINKS palpa_fri)
palpa_add_component(NAME palpa_sim_world DIR ${CMAKE_CURRENT_SOURCE_DIR}/world
  LINKS palpa_sim_wsg50 palpa_sim_tactile palpa_sim_fri palpa_estimation yaml-cpp)
# The operator's hands (place, take, swap, put back), its control socket and its CLI verb.
palpa_add_component(NAME palpa_sim_operator DIR ${CMAKE_CURRENT_SOURCE_DIR}/operator
  LINKS palpa_sim_world palpa_asio CLI11::CLI11 nlohmann_json::nlohmann_json)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
  add_executable(palpa-sim main.cpp)
  target_link_libraries(palpa-sim PRIVATE palpa_sim_world palpa_sim_operator CLI11::CLI11 nlohmann_json::nlohmann_json)
  # Without --config, palpa-sim starts from the installed sim.yaml when it runs installed
  # (PALPA_SIM_INSTALLED_CONFIG, cmake/Packaging.cmake), else from the source tree's config/sim.yaml.
  target_compile_definitions(palpa-sim PRIVATE PALPA_SIM_DEFAULT_CONFIG="${PROJECT_SOURCE_DIR}/config/sim.yaml")
endif()
