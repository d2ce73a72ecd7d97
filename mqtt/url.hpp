#pragma once
// Broker addresses: mqtt://HOST[:PORT] (plain TCP, port 1883 by default) and
// mqtts://HOST[:PORT] (TLS, 8883). HOST is a name, an IPv4 address or a bracketed IPv6 address.
// Credentials never travel in the URL: they come from mqtt.username and mqtt.password_file
// (or windlog collect's --username and --password-file), so that the URL can be logged.

#include <cstdint>
#include <string>
#include <string_view>

#include "common/expected.hpp"

namespace windlog::mqtt {

struct BrokerUrl {
  bool tls = false;
  std::string host;  // without the IPv6 brackets
  std::uint16_t port = 1883;
};

inline constexpr std::uint16_t kDefaultPort = 1883;
inline constexpr std::uint16_t kDefaultTlsPort = 8883;

// The error says what is wrong with text ("mqtt://host:99999: port out of range").
Expected<BrokerUrl, std::string> parse_broker_url(std::string_view text);

// The URL again, in canonical form (mqtt://[::1]:1883).
std::string to_string(const BrokerUrl& url);

}  // namespace windlog::mqtt
