#pragma once
// What a windlog MQTT client needs to reach its broker, shared by the daemon's publisher and
// windlog collect's subscriber.

#include <optional>
#include <string>

#include "mqtt/url.hpp"

namespace windlog::mqtt {

// The last will: published by the broker if the connection drops without a DISCONNECT.
struct Will {
  std::string topic;
  std::string payload;
  bool retain = true;
};

struct ClientOptions {
  BrokerUrl url;
  std::string client_id;  // unique on the broker: a second client with the same id takes over
  std::string username;   // empty: none
  std::string password;   // the password file's first line; used only with a username
  std::string ca_file;    // mqtts: the CA certificates; empty: the system's
  // false: a persistent session, so that the broker keeps QoS 1 messages for this client id
  // while it is away (windlog collect); needs a fixed client_id.
  bool clean_session = true;
  int qos = 1;  // 0 or 1, for every publish and subscription
  int keepalive_s = 30;
  // Messages handed to the socket and not yet acknowledged (QoS 1) or written (QoS 0): at most
  // this many. Beyond it the publisher's own bounded queue holds them.
  int max_inflight = 20;
  // Non-retained messages waiting for the socket; when full the oldest is dropped (counted).
  int queue_messages = 1000;
  // Reconnect backoff: the n-th consecutive failure waits a uniformly jittered time in
  // [d/2, d], d = min(reconnect_max_s, reconnect_min_s * 2^n).
  double reconnect_min_s = 0.5;
  double reconnect_max_s = 30;
  std::optional<Will> will;
};

// The broker and credentials as a user gives them (empty: not given), and what the user calls
// each setting ("mqtt.url" in windlogd.conf, "--broker" for windlog collect), for the errors.
struct BrokerAccess {
  std::string url, username, password_file, ca_file;
};
struct BrokerAccessNames {
  const char* url;
  const char* username;
  const char* password_file;
  const char* ca_file;
};

// Sets out's url, username, password (the password file's first line) and ca_file. Refuses a
// malformed URL, a password file without a user name, a CA file without mqtts://, and a file
// that cannot be read; the error starts with the setting's name.
Expected<void, std::string> apply_broker_access(const BrokerAccess& in,
                                                const BrokerAccessNames& names, ClientOptions& out);

// The first line of a password file, without its line ending. The error names the file.
Expected<std::string, std::string> read_password_file(const std::string& path);

// Whether path can be opened for reading; the error names the file and the reason.
Expected<void, std::string> check_readable(const std::string& path, const char* what);

}  // namespace windlog::mqtt
