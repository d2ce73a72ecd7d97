#include "daemon/mqtt_options.hpp"

#include "mqtt/payload.hpp"
#include "mqtt/topic.hpp"

namespace windlog::daemon {

Expected<void, std::string> resolve_mqtt(MqttOptions& m, const std::string& station) {
  const bool prefix_given = !m.topic_prefix.empty();
  if (m.topic_prefix.empty()) m.topic_prefix = "windlog/" + station;
  if (m.client_id.empty()) m.client_id = "windlogd-" + station;
  // The default follows site.station, which predates MQTT: without mqtt.url it is never used,
  // so a station name that makes no valid topic must not stop a station that does not publish.
  if (auto ok = mqtt::check_topic_prefix(m.topic_prefix); !ok && (prefix_given || m.enabled())) {
    return unexpected("mqtt.topic_prefix: " + ok.error() +
                      (m.topic_prefix == "windlog/" + station ? " (it follows site.station)" : ""));
  }
  if (auto ok = mqtt::check_topic_prefix(m.discovery_prefix); !ok) {
    return unexpected("mqtt.discovery_prefix: " + ok.error());
  }
  if (m.reconnect_min_s > m.reconnect_max_s) {
    return unexpected(std::string("mqtt.reconnect_min_s exceeds mqtt.reconnect_max_s"));
  }
  if (!m.enabled()) {
    for (const auto* given : {&m.username, &m.password_file, &m.ca_file}) {
      if (!given->empty()) {
        return unexpected(std::string("mqtt.username, password_file and ca_file need mqtt.url"));
      }
    }
    return {};
  }
  auto url = mqtt::parse_broker_url(m.url);
  if (!url) return unexpected("mqtt.url: " + url.error());
  mqtt::ClientOptions& c = m.client;
  c = {};
  c.url = *url;
  c.client_id = m.client_id;
  c.username = m.username;
  if (!m.password_file.empty()) {
    if (m.username.empty())
      return unexpected(std::string("mqtt.password_file needs mqtt.username"));
    auto password = mqtt::read_password_file(m.password_file);
    if (!password) return unexpected("mqtt.password_file: " + password.error());
    c.password = *password;
  }
  if (!m.ca_file.empty()) {
    if (!url->tls) return unexpected(std::string("mqtt.ca_file needs an mqtts:// URL"));
    if (auto ok = mqtt::check_readable(m.ca_file, "CA file"); !ok) {
      return unexpected("mqtt.ca_file: " + ok.error());
    }
    c.ca_file = m.ca_file;
  }
  c.qos = m.qos;
  c.keepalive_s = m.keepalive_s;
  c.max_inflight = m.max_inflight;
  c.queue_messages = m.queue_messages;
  c.reconnect_min_s = m.reconnect_min_s;
  c.reconnect_max_s = m.reconnect_max_s;
  c.will = mqtt::Will{m.topic_prefix + "/" + mqtt::kStatusTopic, mqtt::kOffline, true};
  return {};
}

}  // namespace windlog::daemon
