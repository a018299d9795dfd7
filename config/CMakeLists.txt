# palpad's configuration schema (config.hpp: the structs; keys.cpp: the one key table that both
# reads and writes the YAML), beside the shipped YAML files of this folder. It names the phases
# (common/palpa/phase.hpp) and the FRI quality (drivers/fri/messages.hpp, a header: no driver is
# linked), so it links neither estimation nor a driver (tools/check_layers).
palpa_add_component(NAME palpa_config DIR ${CMAKE_CURRENT_SOURCE_DIR}
  LINKS palpa_common yaml-cpp)
