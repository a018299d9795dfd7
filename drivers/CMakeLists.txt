# Device drivers: per device a pure codec and an Asio session; transports in transport/.
# Sources are globbed per folder so each device's folder is self-contained.
file(GLOB_RECURSE palpa_drivers_sources CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/transport/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/wsg50/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/tactile/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/fri/*.cpp)
if(palpa_drivers_sources)
  add_library(palpa_drivers STATIC ${palpa_drivers_sources})
  set(palpa_drivers_scope PUBLIC)
else()  # nothing written yet: keep the target so dependents configure
  add_library(palpa_drivers INTERFACE)
  set(palpa_drivers_scope INTERFACE)
endif()
target_include_directories(palpa_drivers ${palpa_drivers_scope} ${PROJECT_SOURCE_DIR})
target_link_libraries(palpa_drivers ${palpa_drivers_scope} palpa_common palpa_asio palpa_estimation)
# Per-device additions (generated code, extra libraries) live in drivers/<device>/device.cmake.
file(GLOB palpa_driver_extras CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/device.cmake)
foreach(extra IN LISTS palpa_driver_extras)
  include(${extra})
endforeach()
