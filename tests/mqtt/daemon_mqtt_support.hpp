#pragma once
// What the windlogd-against-mosquitto tests share: the simulator's pace and the daemon's MQTT
// arguments.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "tests/broker.hpp"

namespace windlog::tests {

// 20 samples per second of wall time.
inline const std::vector<std::string> kSimArgs{"--preset", "case1", "--speedup", "20"};
inline constexpr std::size_t kDiscoveryConfigs = 5;
inline constexpr std::int64_t kFramePeriodMs =
    1000;  // the frames clock: one nominal second a sample

// windlogd publishing to broker as station, on the frames clock, with fast reconnects.
inline std::vector<std::string> daemon_args(const Broker& broker, const std::string& station,
                                            const std::vector<std::string>& more = {}) {
  std::vector<std::string> a{"--sample-clock",
                             "frames",
                             "--site.station=" + station,
                             "--mqtt.url=" + broker.url(),
                             "--mqtt.reconnect_min_s=0.1",
                             "--mqtt.reconnect_max_s=0.5"};
  a.insert(a.end(), more.begin(), more.end());
  return a;
}

}  // namespace windlog::tests
