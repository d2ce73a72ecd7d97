#include "daemon/mqtt_options.hpp"

#include "mqtt/payload.hpp"
#include "mqtt/topic.hpp"

namespace windlog::daemon {

Expected<void, std::string> resolve_mqtt(MqttOptions& m, const std::string& station) {
  mqtt::ClientOptions& c = m.client;
  const bool prefix_given = !m.topic_prefix.empty();
  if (m.topic_prefix.empty()) m.topic_prefix = "windlog/" + station;
  if (c.client_id.empty()) c.client_id = "windlogd-" + station;
  // The default follows site.station, which predates MQTT: without mqtt.url it is never used,
  // so a station name that makes no valid topic must not stop a station that does not publish.
  if (auto ok = mqtt::check_topic_prefix(m.topic_prefix); !ok && (prefix_given || m.enabled())) {
    return unexpected("mqtt.topic_prefix: " + ok.error() +
                      (m.topic_prefix == "windlog/" + station ? " (it follows site.station)" : ""));
  }
  if (auto ok = mqtt::check_topic_prefix(m.discovery_prefix); !ok) {
    return unexpected("mqtt.discovery_prefix: " + ok.error());
  }
  if (c.reconnect_min_s > c.reconnect_max_s) {
    return unexpected(std::string("mqtt.reconnect_min_s exceeds mqtt.reconnect_max_s"));
  }
  if (!m.enabled()) {
    for (const auto* given : {&c.username, &m.password_file, &c.ca_file}) {
      if (!given->empty()) {
        return unexpected(std::string("mqtt.username, password_file and ca_file need mqtt.url"));
      }
    }
    return {};
  }
  WINDLOG_TRY(mqtt::apply_broker_access(
      {m.url, c.username, m.password_file, c.ca_file},
      {"mqtt.url", "mqtt.username", "mqtt.password_file", "mqtt.ca_file"}, c));
  c.will = mqtt::Will{m.topic_prefix + "/" + mqtt::kStatusTopic, mqtt::kOffline, true};
  return {};
}

}  // namespace windlog::daemon
