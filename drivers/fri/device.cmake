# FRI: the nanopb structures generated at build time from fri_messages.proto (+ .options) with
# Debian's nanopb generator, in their own small library so that the fuzzer can link them without
# the Asio session. Generated C is third-party style code: it is not held to palpa's warnings.
set(palpa_fri_generated ${CMAKE_CURRENT_BINARY_DIR}/fri_generated)
set(palpa_fri_pb_dir ${palpa_fri_generated}/drivers/fri)
add_custom_command(
  OUTPUT ${palpa_fri_pb_dir}/fri_messages.pb.c ${palpa_fri_pb_dir}/fri_messages.pb.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${palpa_fri_pb_dir}
  COMMAND ${NANOPB_GENERATOR} -q -D ${palpa_fri_pb_dir} -f fri_messages.options fri_messages.proto
  WORKING_DIRECTORY ${CMAKE_CURRENT_LIST_DIR}
  DEPENDS ${CMAKE_CURRENT_LIST_DIR}/fri_messages.proto ${CMAKE_CURRENT_LIST_DIR}/fri_messages.options
  COMMENT "nanopb: generating the FRI message structures"
  VERBATIM)
add_library(palpa_fri_pb STATIC ${palpa_fri_pb_dir}/fri_messages.pb.c)
set_target_properties(palpa_fri_pb PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(palpa_fri_pb PUBLIC ${palpa_fri_generated})
target_link_libraries(palpa_fri_pb PUBLIC nanopb::protobuf-nanopb-static)
get_target_property(palpa_fri_type palpa_fri TYPE)
if(palpa_fri_type STREQUAL "INTERFACE_LIBRARY")
  target_link_libraries(palpa_fri INTERFACE palpa_fri_pb)
else()
  target_link_libraries(palpa_fri PUBLIC palpa_fri_pb)
endif()
