// The configuration schema: the key table of the whole file (keys.cpp) and the YAML names of the
// configuration's enumerations.
#pragma once

#include "config/key_table.hpp"

namespace palpa::daemon::config_schema {

// The top level: version, api, logging, realtime, fri, gripper, fingers, limits, tool, explorer,
// store, recognition, in the order they are read (errors come in the order of the file) and
// written.
const Keys<Config>& config_keys();

inline constexpr Names<LogLevel, 7> kLogLevels{{{"trace", LogLevel::kTrace},
                                                {"debug", LogLevel::kDebug},
                                                {"info", LogLevel::kInfo},
                                                {"warn", LogLevel::kWarn},
                                                {"error", LogLevel::kError},
                                                {"critical", LogLevel::kCritical},
                                                {"off", LogLevel::kOff}}};
inline constexpr Names<FriFraming, 2> kFramings{
    {{"1.x", FriFraming::kV1}, {"2.7", FriFraming::kV2_7}}};
// protocols.md §3.5 ConnectionQuality, spelled in lower case as the file has always written it.
inline constexpr Names<fri::Quality, 4> kQualities{{{"poor", fri::Quality::kPoor},
                                                    {"fair", fri::Quality::kFair},
                                                    {"good", fri::Quality::kGood},
                                                    {"excellent", fri::Quality::kExcellent}}};
inline constexpr Names<GripperTransport, 4> kGripperTransports{
    {{"tcp", GripperTransport::kTcp},
     {"udp", GripperTransport::kUdp},
     {"serial", GripperTransport::kSerial},
     {"can", GripperTransport::kCan}}};
inline constexpr Names<FingerTransport, 3> kFingerTransports{
    {{"serial", FingerTransport::kSerial},
     {"tcp", FingerTransport::kTcp},
     {"wsg_script", FingerTransport::kWsgScript}}};
inline constexpr Names<CalibrationModel, 2> kCalibrationModels{
    {{"linear", CalibrationModel::kLinear}, {"network", CalibrationModel::kNetwork}}};
inline constexpr Names<AbortAction, 2> kAbortActions{
    {{"hold", AbortAction::kHold}, {"open", AbortAction::kOpen}}};
inline constexpr Names<RotatePoses, 2> kRotatePoses{
    {{"palpa", RotatePoses::kPalpa}, {"thesis", RotatePoses::kThesis}}};

}  // namespace palpa::daemon::config_schema
