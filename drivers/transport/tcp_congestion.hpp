// The congestion control of a device's TCP connection: one that sends a segment at once.
//
// A gripper's or fingertip's messages are a few bytes each, every cycle, and their order with the
// FRI datagrams matters (a cycle uses the newest reading that came before its datagram). A pacing
// congestion control — BBR, the default on some kernels (this project's CI machines among them) —
// holds a segment back for its pacing timer: measured on loopback, a fingertip frame written before
// a monitoring message was still not in the reader's queue when the reader had that message, in
// ~200 of 4 500 cycles (docs/sim.md, "Bit for bit"). CUBIC, Linux's usual default, paces nothing.
#pragma once

#include <string_view>

#include "palpa/result.hpp"

namespace palpa::transport {

inline constexpr std::string_view kDeviceCongestionControl = "cubic";

// setsockopt(TCP_CONGESTION) on a connected or listening TCP socket; the error names the algorithm
// and the reason (e.g. not in net.ipv4.tcp_allowed_congestion_control). The connection works either
// way: a caller reports the failure and goes on.
Status use_device_congestion_control(int fd);

}  // namespace palpa::transport
