# Pure estimation: Eigen (and OpenCV ml for recognition), no I/O, no Asio, no logging.
file(GLOB_RECURSE palpa_estimation_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(palpa_estimation_sources)
  add_library(palpa_estimation STATIC ${palpa_estimation_sources})
  set(palpa_estimation_scope PUBLIC)
else()  # nothing written yet: keep the target so dependents configure
  add_library(palpa_estimation INTERFACE)
  set(palpa_estimation_scope INTERFACE)
endif()
target_include_directories(palpa_estimation ${palpa_estimation_scope} ${PROJECT_SOURCE_DIR})
target_link_libraries(palpa_estimation ${palpa_estimation_scope} palpa_common Eigen3::Eigen nlohmann_json::nlohmann_json OpenCV::ml)
