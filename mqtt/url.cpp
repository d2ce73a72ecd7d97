#include "mqtt/url.hpp"

#include <charconv>

namespace windlog::mqtt {
namespace {

Expected<BrokerUrl, std::string> fail(std::string_view text, std::string_view why) {
  return unexpected(std::string(text) + ": " + std::string(why));
}

bool host_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' ||
         c == '.' || c == '_';
}

bool ipv6_char(char c) {
  return (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F') || (c >= '0' && c <= '9') || c == ':' ||
         c == '.';
}

}  // namespace

Expected<BrokerUrl, std::string> parse_broker_url(std::string_view text) {
  BrokerUrl url;
  std::string_view rest;
  if (text.starts_with("mqtt://")) {
    rest = text.substr(7);
  } else if (text.starts_with("mqtts://")) {
    url.tls = true;
    url.port = kDefaultTlsPort;
    rest = text.substr(8);
  } else {
    return fail(text, "not an mqtt:// or mqtts:// URL");
  }
  if (rest.ends_with('/')) rest.remove_suffix(1);  // a bare trailing slash is harmless
  if (rest.find('@') != std::string_view::npos) {
    return fail(text, "credentials do not belong in the URL; use the username and password file");
  }
  if (rest.find_first_of("/?#") != std::string_view::npos) {
    return fail(text, "a broker URL has no path, query or fragment");
  }
  std::string_view host, port;
  if (rest.starts_with('[')) {
    const auto close = rest.find(']');
    if (close == std::string_view::npos) return fail(text, "unterminated [IPv6] address");
    host = rest.substr(1, close - 1);
    const auto after = rest.substr(close + 1);
    if (!after.empty()) {
      if (after.front() != ':') return fail(text, "expected :PORT after the IPv6 address");
      port = after.substr(1);
      if (port.empty()) return fail(text, "empty port");
    }
    if (host.empty()) return fail(text, "empty host");
    for (char c : host) {
      if (!ipv6_char(c)) return fail(text, "invalid character in the IPv6 address");
    }
  } else {
    const auto colon = rest.rfind(':');
    host = rest.substr(0, colon);
    if (colon != std::string_view::npos) {
      port = rest.substr(colon + 1);
      if (port.empty()) return fail(text, "empty port");
    }
    if (host.empty()) return fail(text, "empty host");
    for (char c : host) {
      if (!host_char(c)) return fail(text, "invalid character in the host name");
    }
  }
  if (!port.empty()) {
    unsigned value = 0;
    const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
    if (ec != std::errc() || end != port.data() + port.size()) {
      return fail(text, "the port is not a number");
    }
    if (value == 0 || value > 65535) return fail(text, "port out of range 1..65535");
    url.port = static_cast<std::uint16_t>(value);
  }
  url.host = std::string(host);
  return url;
}

std::string to_string(const BrokerUrl& url) {
  const bool v6 = url.host.find(':') != std::string::npos;
  return std::string(url.tls ? "mqtts://" : "mqtt://") + (v6 ? "[" : "") + url.host +
         (v6 ? "]" : "") + ":" + std::to_string(url.port);
}

}  // namespace windlog::mqtt
