# palpad: everything but main() is in the palpa_daemon library so tests can drive it.
file(GLOB_RECURSE palpa_daemon_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER palpa_daemon_sources EXCLUDE REGEX ".*/main\\.cpp$")
if(palpa_daemon_sources)
  add_library(palpa_daemon STATIC ${palpa_daemon_sources})
  set(palpa_daemon_scope PUBLIC)
else()  # nothing written yet: keep the target so dependents configure
  add_library(palpa_daemon INTERFACE)
  set(palpa_daemon_scope INTERFACE)
endif()
target_include_directories(palpa_daemon ${palpa_daemon_scope} ${PROJECT_SOURCE_DIR})
target_link_libraries(palpa_daemon ${palpa_daemon_scope} palpa_estimation palpa_drivers palpa_asio spdlog::spdlog
  yaml-cpp nlohmann_json::nlohmann_json SQLite::SQLite3 PkgConfig::LIBSYSTEMD PkgConfig::LIBPCAP)
add_executable(palpad main.cpp)
target_link_libraries(palpad PRIVATE palpa_daemon)
