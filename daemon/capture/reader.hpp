// Moved to drivers/transport/capture_reader.hpp so that the replay transports (drivers/transport/replay_session.hpp)
// can read captures without depending on the daemon; this header keeps the daemon's include path.
#pragma once

#include "drivers/transport/capture_reader.hpp"
