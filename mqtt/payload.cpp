#include "mqtt/payload.hpp"

#include <cmath>
#include <limits>

namespace windlog::mqtt {
namespace {

using nlohmann::json;

PayloadProblem malformed(std::string message) {
  return {PayloadError::kMalformed, std::move(message)};
}

// The object if text is JSON and carries our version; else why not.
Expected<json, PayloadProblem> ours(std::string_view text) {
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) return unexpected(PayloadProblem{PayloadError::kNotJson, "not JSON"});
  if (!j.is_object() || !j.contains("windlog")) {
    return unexpected(PayloadProblem{PayloadError::kForeign, "no \"windlog\" version field"});
  }
  const auto& v = j["windlog"];
  if (!v.is_number_integer() || v.get<std::int64_t>() != kPayloadVersion) {
    return unexpected(PayloadProblem{
        PayloadError::kForeign,
        "payload version " + v.dump() + " is not " + std::to_string(kPayloadVersion)});
  }
  return j;
}

Expected<std::int64_t, PayloadProblem> integer(const json& j, const char* key) {
  auto it = j.find(key);
  if (it == j.end() || !it->is_number_integer()) {
    return unexpected(malformed(std::string("\"") + key + "\" is missing or not an integer"));
  }
  return it->get<std::int64_t>();
}

Expected<double, PayloadProblem> finite(const json& j, const char* key) {
  auto it = j.find(key);
  if (it == j.end() || !it->is_number() || !std::isfinite(it->get<double>())) {
    return unexpected(malformed(std::string("\"") + key + "\" is missing or not a finite number"));
  }
  return it->get<double>();
}

std::string text_or_empty(const json& j, const char* key) {
  auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}

Expected<Origin, PayloadProblem> origin(const json& j) {
  Origin o;
  auto it = j.find("station");
  if (it == j.end() || !it->is_string() || it->get<std::string>().empty()) {
    return unexpected(malformed("\"station\" is missing or not a string"));
  }
  o.station = it->get<std::string>();
  auto session = integer(j, "session");
  WINDLOG_TRY(session);
  o.session = *session;
  return o;
}

}  // namespace

const char* to_string(PayloadError e) {
  switch (e) {
    case PayloadError::kNotJson:
      return "not_json";
    case PayloadError::kForeign:
      return "foreign";
    case PayloadError::kMalformed:
      return "malformed";
  }
  return "malformed";
}

json origin_json(const Origin& o) {
  return {{"windlog", kPayloadVersion}, {"station", o.station}, {"session", o.session}};
}

json to_json(const SamplePayload& s) {
  json j = origin_json(s.origin);
  j["t_ms"] = s.t_ms;
  j["wind_speed_m_s"] = s.wind_speed_m_s;
  j["temperature_C"] = s.temperature_c ? json(*s.temperature_c) : json();
  j["unit"] = s.unit;
  j["flags"] = s.flags;
  return j;
}

Expected<SamplePayload, PayloadProblem> parse_sample(std::string_view text) {
  auto j = ours(text);
  WINDLOG_TRY(j);
  SamplePayload s;
  auto o = origin(*j);
  WINDLOG_TRY(o);
  s.origin = *o;
  auto t = integer(*j, "t_ms");
  WINDLOG_TRY(t);
  s.t_ms = *t;
  auto speed = finite(*j, "wind_speed_m_s");
  WINDLOG_TRY(speed);
  if (*speed < 0) return unexpected(malformed("\"wind_speed_m_s\" is negative"));
  s.wind_speed_m_s = *speed;
  if (auto it = j->find("temperature_C"); it != j->end() && !it->is_null()) {
    auto temp = finite(*j, "temperature_C");
    WINDLOG_TRY(temp);
    s.temperature_c = *temp;
  }
  s.unit = text_or_empty(*j, "unit");
  if (auto it = j->find("flags"); it != j->end()) {
    if (!it->is_number_unsigned() || it->get<std::uint64_t>() > 0xffffffffu) {
      return unexpected(malformed("\"flags\" is not a 32-bit unsigned integer"));
    }
    s.flags = it->get<std::uint32_t>();
  }
  return s;
}

Expected<StateSummary, PayloadProblem> parse_state(std::string_view text) {
  auto j = ours(text);
  WINDLOG_TRY(j);
  StateSummary s;
  auto o = origin(*j);
  WINDLOG_TRY(o);
  s.origin = *o;
  auto started = integer(*j, "session_started_ms");
  WINDLOG_TRY(started);
  s.session_started_ms = *started;
  auto site = j->find("site");
  if (site == j->end() || !site->is_object()) {
    return unexpected(malformed("\"site\" is missing or not an object"));
  }
  auto height = finite(*site, "height_m");
  WINDLOG_TRY(height);
  auto roughness = finite(*site, "roughness_m");
  WINDLOG_TRY(roughness);
  if (*height <= 0 || *roughness <= 0) {
    return unexpected(malformed("site height_m and roughness_m must be positive"));
  }
  s.site = {text_or_empty(*site, "name"), *height, *roughness, text_or_empty(*site, "terrain")};
  return s;
}

}  // namespace windlog::mqtt
