#pragma once
// [mqtt]: publishing to an MQTT broker (docs/mqtt.md). Off unless mqtt.url is set.

#include <string>

#include "common/expected.hpp"
#include "mqtt/client_options.hpp"

namespace windlog::daemon {

struct MqttOptions {
  std::string url;            // mqtt://HOST[:PORT] or mqtts://HOST[:PORT]; empty: no publishing
  std::string password_file;  // its first line is the password
  std::string topic_prefix;   // default windlog/<site.station>
  bool retain_state = true;   // .../state and .../fit retained
  bool discovery = true;      // Home Assistant discovery configs (false: they are cleared)
  std::string discovery_prefix = "homeassistant";
  // The client's options. The file binds username, ca_file, client_id (default
  // windlogd-<site.station>), qos, queue_messages, max_inflight, keepalive_s and the reconnect
  // delays into it directly; resolve_mqtt() adds the parsed URL, the password and the will.
  mqtt::ClientOptions client;
  bool enabled() const { return !url.empty(); }
};

// Defaults that follow the station, then the checks: the URL, the files (readable), the
// prefixes (no wildcards), the backoff order. The error names the option.
Expected<void, std::string> resolve_mqtt(MqttOptions& m, const std::string& station);

}  // namespace windlog::daemon
