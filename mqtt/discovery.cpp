#include "mqtt/discovery.hpp"

#include <nlohmann/json.hpp>

#include "mqtt/payload.hpp"
#include "mqtt/topic.hpp"

namespace windlog::mqtt {
namespace {

struct SensorSpec {
  const char* object;  // object id and the state field it shows
  const char* name;
  const char* device_class;  // nullptr: none
  const char* unit;
  const char* icon;  // nullptr: the device class's
  int precision;
};

// Units as Home Assistant's device classes accept them (wind_speed: m/s; temperature: °C;
// duration: s). Turbulence intensity has no device class; it is shown in %.
constexpr SensorSpec kSensors[] = {
    {"wind_speed_m_s", "Wind speed", "wind_speed", "m/s", nullptr, 2},
    {"wind_gust_m_s", "Wind gust", "wind_speed", "m/s", "mdi:weather-windy", 2},
    {"temperature_C", "Temperature", "temperature",
     "\xC2\xB0"
     "C",
     nullptr, 1},
    {"turbulence_intensity_pct", "Turbulence intensity", nullptr, "%", "mdi:waves", 1},
    {"model_age_s", "Model age", "duration", "s", "mdi:timer-outline", 0},
};

}  // namespace

std::vector<DiscoveryMessage> discovery_messages(const DiscoveryInput& in) {
  using nlohmann::json;
  const std::string node = discovery_id(in.station);
  json device = {{"identifiers", json::array({"windlog_" + node})},
                 {"name", "windlog " + in.station},
                 {"manufacturer", "Lutron"},
                 {"model", "AM-4204 anemometer (windlogd)"},
                 {"sw_version", in.sw_version}};
  if (!in.site_name.empty()) device["suggested_area"] = in.site_name;
  std::vector<DiscoveryMessage> out;
  for (const auto& s : kSensors) {
    json c = {
        {"name", s.name},
        {"unique_id", "windlog_" + node + "_" + s.object},
        {"state_topic", in.topic_prefix + "/" + kStateTopic},
        // A null field renders as None, which Home Assistant shows as unknown.
        {"value_template", std::string("{{ value_json.") + s.object + " }}"},
        {"unit_of_measurement", s.unit},
        {"state_class", "measurement"},
        {"suggested_display_precision", s.precision},
        {"availability_topic", in.topic_prefix + "/" + kStatusTopic},
        {"payload_available", kOnline},
        {"payload_not_available", kOffline},
        {"device", device},
    };
    if (s.device_class) c["device_class"] = s.device_class;
    if (s.icon) c["icon"] = s.icon;
    out.push_back({in.discovery_prefix + "/sensor/" + node + "/" + s.object + "/config", c.dump()});
  }
  return out;
}

}  // namespace windlog::mqtt
