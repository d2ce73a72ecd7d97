#pragma once
// What Ingest (daemon/ingest.hpp) is told: the [device] section of the configuration. Kept apart
// from ingest.hpp so that the configuration does not pull in Asio and the serial transport.

#include <string>

#include "daemon/replay_options.hpp"
#include "drivers/lutron/reducer.hpp"

namespace windlog::daemon {

struct IngestOptions {
  std::string port = "auto";  // a device path, or "auto" for discovery at every (re)open
  lutron::SampleClock clock = lutron::SampleClock::kHost;
  double silence_s = 5;  // no frame for this long: a "silent" device event
  ReplayOptions replay;  // --replay: a recorded input instead of the port (command line only)
};

}  // namespace windlog::daemon
