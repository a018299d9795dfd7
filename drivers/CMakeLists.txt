# Device drivers: per device a pure codec and an Asio session; transports in transport/.
# palpa_drivers is the layer's target; each folder is a component of it that builds alone.
palpa_add_component(NAME palpa_transport DIR ${CMAKE_CURRENT_SOURCE_DIR}/transport LINKS palpa_asio)
palpa_add_component(NAME palpa_wsg50 DIR ${CMAKE_CURRENT_SOURCE_DIR}/wsg50 LINKS palpa_transport)
palpa_add_component(NAME palpa_tactile DIR ${CMAKE_CURRENT_SOURCE_DIR}/tactile LINKS palpa_transport)
palpa_add_component(NAME palpa_fri DIR ${CMAKE_CURRENT_SOURCE_DIR}/fri LINKS palpa_transport palpa_robot)
# Per-device additions (generated code, extra libraries) live in drivers/<device>/device.cmake.
file(GLOB palpa_driver_extras CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/device.cmake)
foreach(extra IN LISTS palpa_driver_extras)
  include(${extra})
endforeach()
add_library(palpa_drivers INTERFACE)
target_link_libraries(palpa_drivers INTERFACE palpa_transport palpa_wsg50 palpa_tactile palpa_fri)
