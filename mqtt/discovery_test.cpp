#include "mqtt/discovery.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <nlohmann/json.hpp>
#include <set>
#include <string_view>

namespace windlog::mqtt {
namespace {

using nlohmann::json;

// What Home Assistant's MQTT sensor schema requires of these configs: the topic layout, ids of
// [a-zA-Z0-9_-], a unique_id for an entity that has a device, a device with identifiers, and
// units that its device classes accept.
TEST(Discovery, ConfigsMeetHomeAssistantsSensorSchema) {
  DiscoveryInput in{"homeassistant", "roof mast", "windlog/roof mast", "Roof", "windlogd 0.1.0"};
  const auto messages = discovery_messages(in);
  ASSERT_EQ(messages.size(), 5u);
  // homeassistant/sensor/<id>/<id>/config, each id of [a-zA-Z0-9_-]+.
  auto is_id = [](std::string_view id) {
    return !id.empty() && std::all_of(id.begin(), id.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
    });
  };
  auto topic_ok = [&](std::string_view t) {
    const std::string_view head = "homeassistant/sensor/", tail = "/config";
    if (!t.starts_with(head) || !t.ends_with(tail)) return false;
    t = t.substr(head.size(), t.size() - head.size() - tail.size());
    const auto slash = t.find('/');
    return slash != std::string_view::npos && is_id(t.substr(0, slash)) &&
           is_id(t.substr(slash + 1));
  };
  const std::set<std::pair<std::string, std::string>> class_units = {{"wind_speed", "m/s"},
                                                                     {"temperature",
                                                                      "\xC2\xB0"
                                                                      "C"},
                                                                     {"duration", "s"},
                                                                     {"", "%"}};
  std::set<std::string> unique_ids, objects;
  json first_device;
  for (const auto& m : messages) {
    SCOPED_TRACE(m.topic);
    EXPECT_TRUE(topic_ok(m.topic));
    const json c = json::parse(m.payload);
    ASSERT_TRUE(c.is_object());
    EXPECT_EQ(c["state_topic"], "windlog/roof mast/state");
    EXPECT_EQ(c["availability_topic"], "windlog/roof mast/status");
    EXPECT_EQ(c["payload_available"], "online");
    EXPECT_EQ(c["payload_not_available"], "offline");
    EXPECT_EQ(c["state_class"], "measurement");
    ASSERT_TRUE(c["unique_id"].is_string());
    EXPECT_TRUE(unique_ids.insert(c["unique_id"]).second) << "unique ids differ";
    const std::string tmpl = c["value_template"];
    EXPECT_EQ(tmpl.rfind("{{ value_json.", 0), 0u);
    objects.insert(tmpl.substr(14, tmpl.size() - 17));
    const std::string cls = c.value("device_class", "");
    EXPECT_TRUE(class_units.count({cls, c["unit_of_measurement"]})) << cls;
    ASSERT_TRUE(c["device"]["identifiers"].is_array());
    EXPECT_EQ(c["device"]["identifiers"][0], "windlog_roof_mast");
    if (first_device.is_null()) first_device = c["device"];
    EXPECT_EQ(c["device"], first_device) << "one device block for all";
  }
  EXPECT_EQ(objects, (std::set<std::string>{"wind_speed_m_s", "wind_gust_m_s", "temperature_C",
                                            "turbulence_intensity_pct", "model_age_s"}));
}

TEST(Discovery, UsesTheGivenPrefix) {
  const auto messages = discovery_messages({"ha", "s1", "x/s1", "", "v"});
  for (const auto& m : messages) EXPECT_EQ(m.topic.rfind("ha/sensor/s1/", 0), 0u) << m.topic;
  EXPECT_FALSE(json::parse(messages[0].payload)["device"].contains("suggested_area"));
}

}  // namespace
}  // namespace windlog::mqtt
