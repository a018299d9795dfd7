# Pure estimation: Eigen (and OpenCV ml for recognition), no I/O, no Asio, no logging.
palpa_add_component(NAME palpa_estimation DIR ${CMAKE_CURRENT_SOURCE_DIR}
  LINKS palpa_common palpa_robot Eigen3::Eigen nlohmann_json::nlohmann_json OpenCV::ml)
