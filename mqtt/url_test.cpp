#include "mqtt/url.hpp"

#include <gtest/gtest.h>

namespace windlog::mqtt {
namespace {

TEST(BrokerUrl, ParsesHostsPortsAndSchemes) {
  struct Case {
    const char* text;
    bool tls;
    const char* host;
    unsigned port;
  };
  const Case cases[] = {
      {"mqtt://127.0.0.1", false, "127.0.0.1", 1883},
      {"mqtt://broker.example:1884", false, "broker.example", 1884},
      {"mqtts://broker.example", true, "broker.example", 8883},
      {"mqtts://broker.example:443/", true, "broker.example", 443},
      {"mqtt://[::1]:1999", false, "::1", 1999},
      {"mqtt://[fe80::1]", false, "fe80::1", 1883},
      {"mqtt://localhost:65535", false, "localhost", 65535},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.text);
    auto url = parse_broker_url(c.text);
    ASSERT_TRUE(url) << url.error();
    EXPECT_EQ(url->tls, c.tls);
    EXPECT_EQ(url->host, c.host);
    EXPECT_EQ(url->port, c.port);
  }
}

TEST(BrokerUrl, RefusesMalformedUrlsWithTheReason) {
  struct Case {
    const char* text;
    const char* reason;
  };
  const Case cases[] = {
      {"", "not an mqtt://"},
      {"http://broker:1883", "not an mqtt://"},
      {"mqtt://", "empty host"},
      {"mqtt://:1883", "empty host"},
      {"mqtt://host:", "empty port"},
      {"mqtt://host:0", "out of range"},
      {"mqtt://host:65536", "out of range"},
      {"mqtt://host:18x3", "not a number"},
      {"mqtt://host:-1", "not a number"},
      {"mqtt://user:pw@host", "credentials"},
      {"mqtt://host/topic", "no path"},
      {"mqtt://host?x=1", "no path"},
      {"mqtt://[::1", "unterminated"},
      {"mqtt://[::1]x", "expected :PORT"},
      {"mqtt://[]:1883", "empty host"},
      {"mqtt://ho st", "invalid character"},
      {"mqtt://[::g]", "invalid character"},
      {"MQTT://host", "not an mqtt://"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.text);
    auto url = parse_broker_url(c.text);
    ASSERT_FALSE(url);
    EXPECT_NE(url.error().find(c.reason), std::string::npos) << url.error();
    EXPECT_EQ(url.error().rfind(c.text, 0), 0u) << "the error starts with the URL";
  }
}

TEST(BrokerUrl, PrintsCanonically) {
  EXPECT_EQ(to_string(*parse_broker_url("mqtt://[::1]")), "mqtt://[::1]:1883");
  EXPECT_EQ(to_string(*parse_broker_url("mqtts://h/")), "mqtts://h:8883");
}

}  // namespace
}  // namespace windlog::mqtt
