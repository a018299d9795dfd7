// The key table's rows of the cell's devices (device_keys.cpp): fri, gripper (with gripper.can)
// and the list of the two fingers.
#pragma once

#include "config/key_table.hpp"

namespace palpa::daemon::config_schema {

const Keys<FriConfig>& fri_keys();
const Keys<CanConfig>& can_keys();
const Keys<GripperConfig>& gripper_keys();
const Keys<FingerConfig>& finger_keys();  // one finger; its place's defaults are read_fingers'
void read_fingers(SectionReader& top, Config& config, const ReadContext& ctx);
void write_fingers(YAML::Emitter& out, const Config& c);

}  // namespace palpa::daemon::config_schema
