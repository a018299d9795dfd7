# palpad's configuration schema (config.hpp: the structs; keys.cpp: the one key table that both
# reads and writes the YAML), beside the shipped YAML files of this folder. It names the phases
# (common/palpa/phase.hpp) and the FRI quality (drivers/fri/messages.hpp, a header: no driver is
# linked), so it links neither estimation nor a driver (tools/check_layers). The robot model gives
# the iiwa 7's rated joint speeds that limits.joint_speed_limit is checked against.
palpa_add_component(NAME palpa_config DIR ${CMAKE_CURRENT_SOURCE_DIR}
  LINKS palpa_common palpa_robot yaml-cpp)
