#pragma once
// The archive behind `windlog collect` (docs/cli.md): what each MQTT message heard from windlogd
// stations becomes in ONE central store. Pure apart from the store it is given, so that the rules
// are tested without a broker (cli_collect_test.cpp).
//
// Rules:
// - The station key is the topic without its last level ("windlog/roof" for
//   "windlog/roof/sample"). A last level of "state" is read with mqtt::parse_state, "sample" with
//   mqtt::parse_sample; every other topic is counted as ignored.
// - A refused payload is counted by its mqtt::PayloadError and skipped, never stored.
// - A station's samples are stored once the state of the same remote session (origin.session)
//   is known; until then they wait in a per-station buffer of at most max_buffered_samples
//   (oldest dropped first, counted as buffer_dropped), and are stored in arrival order when it
//   comes.
// - The first stored sample of a (station key, remote session) opens a central session with the
//   state's start time and site; a sample of another remote session closes the station's open
//   central session at its last sample's t_ms and opens a new one; so does a state of the open
//   remote session with another session_started_ms (the station's database was replaced).
// - A sample whose t_ms is not after the central session's previous one (a QoS 1 redelivery) is
//   counted as a duplicate and skipped, and so is a sample of a remote session already closed in
//   this run at or before that session's last t_ms (it would otherwise open a session of one
//   duplicate). Any other refusal of the store is counted as refused.
//
// Not thread-safe: one thread calls on_message, flush and close_all.

#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>

#include "mqtt/payload.hpp"
#include "store/store.hpp"

namespace windlog::cli {

struct CollectCounters {
  std::uint64_t stations = 0;        // station keys with at least one central session
  std::uint64_t sessions = 0;        // central sessions opened
  std::uint64_t samples = 0;         // samples accepted by the store
  std::uint64_t duplicates = 0;      // t_ms not after the previous one: skipped
  std::uint64_t not_json = 0;        // payloads that are not JSON
  std::uint64_t foreign = 0;         // JSON, but not "windlog": 1
  std::uint64_t malformed = 0;       // ours, but a field missing or out of range
  std::uint64_t ignored = 0;         // topics that are neither .../state nor .../sample
  std::uint64_t buffer_dropped = 0;  // buffered samples whose state never came in time
  std::uint64_t refused = 0;         // samples or sessions the store refused otherwise
};

// The archive's bounds.
struct CollectArchiveOptions {
  // Samples waiting for their state, per station. Above mosquitto's default
  // max_queued_messages (1000), so that a persistent session's backlog, which the broker
  // delivers before the retained state, fits.
  std::size_t max_buffered_samples = 1200;
  // Remote sessions whose state is remembered per station: a daemon restart makes a new one
  // while the old session's last samples may still be in flight.
  std::size_t max_states_per_station = 4;
  // Problem lines written to the log: at most one per (station, kind), and this many in all.
  std::size_t max_problem_lines = 32;
};

using CollectLogFn = std::function<void(const std::string& line)>;

class CollectArchive {
 public:
  // broker_url names the broker in each central session's device_path
  // ("<broker_url>/<station key>"); log gets one line per problem (no trailing newline).
  CollectArchive(store::Store& store, std::string broker_url, CollectLogFn log,
                 CollectArchiveOptions options = {});

  // One message as received. Never fails: every outcome is counted.
  void on_message(std::string_view topic, std::string_view payload);

  // Commits the store's buffered samples; false (logged once per failing spell) if it could
  // not, in which case the store keeps them for the next call.
  bool flush();

  // Closes every open central session at its last sample's t_ms (which commits its samples) and
  // counts the samples still waiting for a state as buffer_dropped. False if a close failed.
  bool close_all();

  const CollectCounters& counters() const { return counters_; }

 private:
  struct OpenCentral {
    store::SessionId id = 0;
    std::int64_t remote_session = 0;
    std::optional<std::int64_t> last_t_ms;
    std::int64_t started_ms = 0;
  };
  struct StationState {
    std::map<std::int64_t, mqtt::StateSummary> states;  // by remote session
    std::deque<std::int64_t> state_order;               // remote sessions, oldest first
    std::deque<mqtt::SamplePayload> waiting;            // samples without their state yet
    std::optional<OpenCentral> open;
    // Remote sessions archived and closed in this run: their last t_ms, so that a late
    // redelivery of one counts as a duplicate instead of opening yet another central session.
    std::map<std::int64_t, std::int64_t> closed_last_t_ms;
    bool ever_opened = false;
  };

  void on_state(const std::string& key, std::string_view payload);
  void on_sample(const std::string& key, std::string_view payload);
  void store_sample(const std::string& key, StationState& st, const mqtt::SamplePayload& s);
  bool open_central(const std::string& key, StationState& st, const mqtt::StateSummary& state);
  bool close_central(const std::string& key, StationState& st);
  void count_problem(const std::string& key, const char* kind, const mqtt::PayloadProblem& p);
  // Writes line unless (key, kind) was logged already or the line budget is spent.
  void log_once(const std::string& key, const std::string& kind, const std::string& line);

  store::Store& store_;
  std::string broker_url_;
  CollectLogFn log_;
  CollectArchiveOptions options_;
  CollectCounters counters_;
  std::map<std::string, StationState, std::less<>> stations_;
  std::set<std::pair<std::string, std::string>> logged_;
  std::size_t lines_logged_ = 0;
  bool flush_failing_ = false;
};

}  // namespace windlog::cli
