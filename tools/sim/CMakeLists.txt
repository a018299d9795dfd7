# palpa-sim and the device emulators. Each emulator folder (wsg50/, tactile/, fri/, world/) is
# globbed into the palpa_sim library; main.cpp is the palpa-sim program.
file(GLOB_RECURSE palpa_sim_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp)
if(palpa_sim_sources)
  add_library(palpa_sim STATIC ${palpa_sim_sources})
  target_include_directories(palpa_sim PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(palpa_sim PUBLIC palpa_drivers palpa_estimation palpa_asio yaml-cpp
    nlohmann_json::nlohmann_json)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
    add_executable(palpa-sim main.cpp)
    target_link_libraries(palpa-sim PRIVATE palpa_sim CLI11::CLI11)
  endif()
endif()
