#include "cli/collect_archive.hpp"

#include <algorithm>
#include <vector>

namespace windlog::cli {
namespace {

// Where a topic splits into its station key and its last level; nullopt for a topic without a
// station key ("sample", "/sample").
std::optional<std::pair<std::string_view, std::string_view>> split_topic(std::string_view topic) {
  const auto slash = topic.rfind('/');
  if (slash == std::string_view::npos || slash == 0) return std::nullopt;
  return std::pair{topic.substr(0, slash), topic.substr(slash + 1)};
}

store::SampleRow to_row(const mqtt::SamplePayload& s) {
  store::SampleRow row;
  row.t_ms = s.t_ms;
  row.speed_ms = s.wind_speed_m_s;
  row.temp_c = s.temperature_c ? *s.temperature_c : store::kNoTemperature;
  row.unit_code = s.unit;
  row.flags = s.flags;
  return row;
}

}  // namespace

CollectArchive::CollectArchive(store::Store& store, std::string broker_url, CollectLogFn log,
                               CollectArchiveOptions options)
    : store_(store), broker_url_(std::move(broker_url)), log_(std::move(log)), options_(options) {}

void CollectArchive::on_message(std::string_view topic, std::string_view payload) {
  const auto parts = split_topic(topic);
  if (!parts) {
    ++counters_.ignored;
    return;
  }
  const std::string key(parts->first);
  if (parts->second == mqtt::kStateTopic) {
    on_state(key, payload);
  } else if (parts->second == mqtt::kSampleTopic) {
    on_sample(key, payload);
  } else {
    ++counters_.ignored;
  }
}

void CollectArchive::on_state(const std::string& key, std::string_view payload) {
  auto parsed = mqtt::parse_state(payload);
  if (!parsed) return count_problem(key, mqtt::kStateTopic, parsed.error());
  const std::int64_t remote = parsed->origin.session;
  StationState& st = stations_[key];
  // The same session id with another start: the station's database was replaced, and its ids
  // began again. That is another recording, so the next sample opens another central session.
  if (st.open && st.open->remote_session == remote &&
      st.open->started_ms != parsed->session_started_ms) {
    close_central(key, st);
    st.closed_last_t_ms.erase(remote);
  }
  if (st.states.insert_or_assign(remote, std::move(*parsed)).second) {
    st.state_order.push_back(remote);
    while (st.state_order.size() > std::max<std::size_t>(1, options_.max_states_per_station)) {
      st.states.erase(st.state_order.front());
      st.state_order.pop_front();
    }
  }
  // The samples that waited for this state, in the order they came; the others wait on.
  std::vector<mqtt::SamplePayload> ready;
  std::deque<mqtt::SamplePayload> still_waiting;
  for (auto& s : st.waiting) {
    if (s.origin.session == remote) {
      ready.push_back(std::move(s));
    } else {
      still_waiting.push_back(std::move(s));
    }
  }
  st.waiting = std::move(still_waiting);
  for (const auto& s : ready) store_sample(key, st, s);
}

void CollectArchive::on_sample(const std::string& key, std::string_view payload) {
  auto parsed = mqtt::parse_sample(payload);
  if (!parsed) return count_problem(key, mqtt::kSampleTopic, parsed.error());
  StationState& st = stations_[key];
  if (st.states.count(parsed->origin.session) != 0) return store_sample(key, st, *parsed);
  st.waiting.push_back(std::move(*parsed));
  if (st.waiting.size() > options_.max_buffered_samples) {
    st.waiting.pop_front();
    ++counters_.buffer_dropped;
    log_once(key, "buffer",
             key + ": more than " + std::to_string(options_.max_buffered_samples) +
                 " samples wait for the station's state; dropping the oldest (counted as "
                 "buffer_dropped)");
  }
}

void CollectArchive::store_sample(const std::string& key, StationState& st,
                                  const mqtt::SamplePayload& s) {
  const std::int64_t remote = s.origin.session;
  if (!st.open || st.open->remote_session != remote) {
    if (auto closed = st.closed_last_t_ms.find(remote);
        closed != st.closed_last_t_ms.end() && s.t_ms <= closed->second) {
      ++counters_.duplicates;
      return;
    }
    if (st.open) close_central(key, st);
    const auto state = st.states.find(remote);
    if (state == st.states.end() || !open_central(key, st, state->second)) return;
  }
  auto appended = store_.append(st.open->id, to_row(s));
  if (appended) {
    ++counters_.samples;
    st.open->last_t_ms = s.t_ms;
  } else if (appended.error().code == store::StoreErrc::kConstraint) {
    ++counters_.duplicates;
  } else {
    ++counters_.refused;
    log_once(key, "refused",
             key + ": sample at t_ms " + std::to_string(s.t_ms) +
                 " refused by the store: " + appended.error().describe());
  }
}

bool CollectArchive::open_central(const std::string& key, StationState& st,
                                  const mqtt::StateSummary& state) {
  store::SessionInfo info;
  info.started_ms = state.session_started_ms;
  info.device_path = broker_url_ + "/" + key;
  info.site = state.site.name;
  info.height_m = state.site.height_m;
  info.roughness_m = state.site.roughness_m;
  info.terrain = state.site.terrain;
  info.notes = "windlog collect: station " + state.origin.station + ", remote session " +
               std::to_string(state.origin.session) + ", topic " + key;
  auto id = store_.open_session(info);
  if (!id) {
    // The sample that wanted the session is lost; the next one tries again.
    ++counters_.refused;
    log_once(key, "open", key + ": cannot open a central session: " + id.error().describe());
    return false;
  }
  st.open = OpenCentral{*id, state.origin.session, std::nullopt, info.started_ms};
  ++counters_.sessions;
  if (!st.ever_opened) ++counters_.stations;
  st.ever_opened = true;
  return true;
}

bool CollectArchive::close_central(const std::string& key, StationState& st) {
  const OpenCentral open = *st.open;
  st.open.reset();
  if (open.last_t_ms) {
    st.closed_last_t_ms[open.remote_session] = *open.last_t_ms;
    // Remote session ids only grow, so the smallest is the one least likely to come back.
    while (st.closed_last_t_ms.size() > std::max<std::size_t>(1, options_.max_states_per_station)) {
      st.closed_last_t_ms.erase(st.closed_last_t_ms.begin());
    }
  }
  // A session left open here is closed by the next writer's recover_open_sessions().
  auto closed = store_.close_session(open.id, open.last_t_ms.value_or(open.started_ms));
  if (closed) return true;
  log_once(key, "close",
           key + ": cannot close central session " + std::to_string(open.id) + ": " +
               closed.error().describe());
  return false;
}

bool CollectArchive::flush() {
  auto flushed = store_.flush();
  if (!flushed) {
    if (!flush_failing_ && log_) {
      log_("flush failed, the samples stay buffered and are retried: " +
           flushed.error().describe());
    }
    flush_failing_ = true;
    return false;
  }
  if (flush_failing_ && log_) log_("flush succeeded again");
  flush_failing_ = false;
  return true;
}

bool CollectArchive::close_all() {
  bool ok = true;
  for (auto& [key, st] : stations_) {
    if (st.open) ok = close_central(key, st) && ok;
    if (!st.waiting.empty()) {
      counters_.buffer_dropped += st.waiting.size();
      if (log_) {
        log_(key + ": " + std::to_string(st.waiting.size()) +
             " samples never got their station's state; dropped (counted as buffer_dropped)");
      }
      st.waiting.clear();
    }
  }
  return flush() && ok;
}

void CollectArchive::count_problem(const std::string& key, const char* kind,
                                   const mqtt::PayloadProblem& p) {
  switch (p.code) {
    case mqtt::PayloadError::kNotJson:
      ++counters_.not_json;
      break;
    case mqtt::PayloadError::kForeign:
      ++counters_.foreign;
      break;
    case mqtt::PayloadError::kMalformed:
      ++counters_.malformed;
      break;
  }
  const std::string code = mqtt::to_string(p.code);
  log_once(key, std::string(kind) + "/" + code,
           key + "/" + kind + ": payload refused [" + code + "]: " + p.message +
               " (further ones of this station and kind are only counted)");
}

void CollectArchive::log_once(const std::string& key, const std::string& kind,
                              const std::string& line) {
  if (!log_ || lines_logged_ >= options_.max_problem_lines) return;
  if (!logged_.emplace(key, kind).second) return;
  ++lines_logged_;
  log_(lines_logged_ == options_.max_problem_lines
           ? line + "; no more problem lines from now on, only counters"
           : line);
}

}  // namespace windlog::cli
