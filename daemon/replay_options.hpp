#pragma once
// What `windlogd --replay FILE [--speed X] [--replay-start T] [--exit-at-end]` asks for: a
// recorded input in place of the serial port (docs/operations.md, "Replaying a capture or a
// CSV"). Command line only; kept apart from the replay code so the configuration does not pull
// in Asio.

#include <string>

namespace windlog::daemon {

struct ReplayOptions {
  std::string path;   // empty: no replay, read device.port
  double speed = 1;   // replay seconds per wall-clock second; 0: as fast as possible
  std::string start;  // origin of the replay clock (epoch ms or ISO-8601 UTC); "": start-up time
  bool exit_at_end = false;  // shut down (as on SIGTERM) once the replay has been stored

  bool enabled() const { return !path.empty(); }
};

// The highest --speed: beyond it a 1 Hz replay is as fast as possible anyway.
inline constexpr double kMaxReplaySpeed = 1e6;

}  // namespace windlog::daemon
