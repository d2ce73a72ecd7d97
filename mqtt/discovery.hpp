#pragma once
// Home Assistant MQTT discovery for one station: the retained config messages that make its
// sensors appear in Home Assistant with no YAML. Each sensor reads its value from the station's
// retained .../state with a value_template, shares one device block, and is available while
// .../status is "online" (the will makes it "offline").
//
// Topic: <discovery_prefix>/sensor/<node>/<object>/config, node = discovery_id(station).

#include <string>
#include <vector>

namespace windlog::mqtt {

struct DiscoveryInput {
  std::string discovery_prefix = "homeassistant";
  std::string station;       // site.station
  std::string topic_prefix;  // where the station publishes (status, state)
  std::string site_name;     // the device's suggested area; may be empty
  std::string sw_version;    // windlogd's version
};

struct DiscoveryMessage {
  std::string topic;
  std::string payload;  // JSON object
};

// Wind speed, gust (maximum of the last 3 s), temperature, turbulence intensity and model age.
std::vector<DiscoveryMessage> discovery_messages(const DiscoveryInput& in);

}  // namespace windlog::mqtt
