// The one clock of the simulated cell: world time runs `speed` times as fast as wall time, so that
// every emulator (FRI send period, gripper motions, fingertip frames) speeds up together.
#pragma once

#include <chrono>

namespace palpa::sim {

class WorldClock {
 public:
  using WallClock = std::chrono::steady_clock;

  // speed > 0; 1 is real time.
  explicit WorldClock(double speed, WallClock::time_point start = WallClock::now());

  double speed() const { return speed_; }
  // World seconds since the start at wall time `wall`.
  double world_time(WallClock::time_point wall) const;
  // The wall time at which the world reaches `world` seconds.
  WallClock::time_point wall_time(double world) const;
  // A world duration (s) as the wall duration it takes.
  WallClock::duration wall_duration(double world_seconds) const;

 private:
  double speed_;
  WallClock::time_point start_;
};

}  // namespace palpa::sim
