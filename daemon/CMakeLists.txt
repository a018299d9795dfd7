# palpad: everything but main() is in the palpa_daemon library so tests can drive it.
palpa_add_component(NAME palpa_daemon DIR ${CMAKE_CURRENT_SOURCE_DIR}
  LINKS palpa_config palpa_store palpa_estimation palpa_drivers palpa_capture palpa_asio spdlog::spdlog
        yaml-cpp nlohmann_json::nlohmann_json PkgConfig::LIBSYSTEMD)
add_executable(palpad main.cpp)
target_link_libraries(palpad PRIVATE palpa_daemon CLI11::CLI11)
