#pragma once
// What the windlogd-against-mosquitto tests share: the simulator's pace, the daemon's MQTT
// arguments, and the daemon's own record to compare with what was heard.

#include <cstddef>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "store/store.hpp"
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

struct Stored {
  std::int64_t session = 0;
  std::map<std::int64_t, store::SampleRow> samples;  // by t_ms
  std::vector<std::string> event_kinds;
};

// The daemon's only session, as committed, read through a read-only connection.
inline Stored read_store(const fs::path& db) {
  Stored out;
  store::OpenOptions o;
  o.read_only = true;
  auto s = store::Store::open(db.string(), o);
  if (!s) throw std::runtime_error(s.error().describe());
  auto sessions = s->list_sessions();
  if (!sessions || sessions->size() != 1) throw std::runtime_error("not exactly one session");
  out.session = sessions->front().id;
  if (!s->scan_samples(out.session, {}, [&](const store::SampleRow& r) {
        out.samples[r.t_ms] = r;
        return true;
      })) {
    throw std::runtime_error("scan_samples failed");
  }
  auto events = s->list_events(out.session);
  if (!events) throw std::runtime_error("list_events failed");
  for (const auto& e : *events) out.event_kinds.emplace_back(store::to_string(e.kind));
  return out;
}

}  // namespace windlog::tests
