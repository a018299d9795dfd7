#include "tools/sim/world/world_clock.hpp"

namespace palpa::sim {

WorldClock::WorldClock(double speed, WallClock::time_point start)
    : speed_(speed > 0.0 ? speed : 1.0), start_(start) {}

double WorldClock::world_time(WallClock::time_point wall) const {
  return speed_ * std::chrono::duration<double>(wall - start_).count();
}

WorldClock::WallClock::duration WorldClock::wall_duration(double world_seconds) const {
  return std::chrono::duration_cast<WallClock::duration>(
      std::chrono::duration<double>(world_seconds / speed_));
}

WorldClock::WallClock::time_point WorldClock::wall_time(double world) const {
  return start_ + wall_duration(world);
}

}  // namespace palpa::sim
