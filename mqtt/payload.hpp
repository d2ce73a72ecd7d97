#pragma once
// The JSON payloads windlogd publishes that windlog collect reads back (docs/mqtt.md has every
// topic and field). Each payload is one JSON object with "windlog": 1 (this schema's version),
// the station name and the publishing daemon's session id; field names carry their units.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "common/expected.hpp"

namespace windlog::mqtt {

inline constexpr int kPayloadVersion = 1;

// Topic levels under the station's prefix.
inline constexpr const char* kStatusTopic = "status";
inline constexpr const char* kSampleTopic = "sample";
inline constexpr const char* kFitTopic = "fit";
inline constexpr const char* kEventTopic = "event";
inline constexpr const char* kStateTopic = "state";
inline constexpr const char* kOnline = "online";
inline constexpr const char* kOffline = "offline";

// Where a payload came from: the station and the daemon's recording session on it.
struct Origin {
  std::string station;
  std::int64_t session = 0;
};

// .../sample: one 1 Hz reading, as the daemon stored it.
struct SamplePayload {
  Origin origin;
  std::int64_t t_ms = 0;
  double wind_speed_m_s = 0;
  std::optional<double> temperature_c;  // null when the meter sent none
  std::string unit;                     // the frame's unit code ("08")
  std::uint32_t flags = 0;              // the driver's quality bits
};

// The site part of .../state, which collect copies into the sessions it opens.
struct SiteInfo {
  std::string name;
  double height_m = 0;
  double roughness_m = 0;
  std::string terrain;
};

// What collect needs of .../state.
struct StateSummary {
  Origin origin;
  std::int64_t session_started_ms = 0;
  SiteInfo site;
};

nlohmann::json to_json(const SamplePayload& s);
nlohmann::json origin_json(const Origin& o);  // {"windlog": 1, "station": ..., "session": ...}

// Why a payload was refused: not JSON, not ours (no "windlog": 1), or ours but malformed.
enum class PayloadError { kNotJson, kForeign, kMalformed };
struct PayloadProblem {
  PayloadError code;
  std::string message;
};
const char* to_string(PayloadError e);

Expected<SamplePayload, PayloadProblem> parse_sample(std::string_view text);
Expected<StateSummary, PayloadProblem> parse_state(std::string_view text);

}  // namespace windlog::mqtt
