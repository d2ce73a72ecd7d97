#pragma once
// [mqtt]: publishing to an MQTT broker (docs/mqtt.md). Off unless mqtt.url is set.

#include <string>

#include "common/expected.hpp"
#include "mqtt/client_options.hpp"

namespace windlog::daemon {

struct MqttOptions {
  std::string url;  // mqtt://HOST[:PORT] or mqtts://HOST[:PORT]; empty: no publishing
  std::string username;
  std::string password_file;  // its first line is the password
  std::string ca_file;        // mqtts: CA certificates; empty: the system's
  std::string topic_prefix;   // default windlog/<site.station>
  std::string client_id;      // default windlogd-<site.station>
  int qos = 1;
  bool retain_state = true;  // .../state and .../fit retained
  bool discovery = true;     // Home Assistant discovery configs (false: they are cleared)
  std::string discovery_prefix = "homeassistant";
  int queue_messages = 1000;
  int max_inflight = 20;
  int keepalive_s = 30;
  double reconnect_min_s = 0.5;
  double reconnect_max_s = 30;

  // Filled by resolve_mqtt(): the client's options, with the URL parsed and the password read.
  mqtt::ClientOptions client;
  bool enabled() const { return !url.empty(); }
};

// Defaults that follow the station, then the checks: the URL, the files (readable), the
// prefixes (no wildcards), the backoff order. The error names the option.
Expected<void, std::string> resolve_mqtt(MqttOptions& m, const std::string& station);

}  // namespace windlog::daemon
