// The [mqtt] options as parse_invocation() and parse_config_text() check them: every bad value
// is refused with a message naming its option, and the defaults follow site.station.
#include "daemon/mqtt_options.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "daemon/config.hpp"

namespace windlog::daemon {
namespace {

namespace fs = std::filesystem;
constexpr const char* kWebRoot = "/srv/web";
constexpr const char* kUrl = "--mqtt.url=mqtt://127.0.0.1:1883";

class MqttOptionsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/windlog-mqtt-options-XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    write("password", "s3cret\r\nsecond line\n");
    write("empty-first-line", "\nsecond line\n");
    write("ca.pem", "-----BEGIN CERTIFICATE-----\n");
    write("config", "");
  }
  void TearDown() override { fs::remove_all(dir_); }
  void write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  Expected<Invocation, ConfigError> parse(std::vector<std::string> args) const {
    args.insert(args.begin(), {"--config", path("config")});
    return parse_invocation(args, kWebRoot);
  }
  fs::path dir_;
};

TEST_F(MqttOptionsTest, EveryBadValueIsRefusedNamingItsOption) {
  struct Case {
    std::vector<std::string> args;
    std::string names;  // expected in the message
  };
  const std::string missing = path("no-such-file");
  // root reads a file of mode 000, so "unreadable" is a missing file or a directory.
  const std::string directory = dir_.string();
  const std::vector<Case> cases = {
      {{"--mqtt.url=http://127.0.0.1:1883"}, "mqtt.url"},
      {{"--mqtt.url=mqtt://"}, "mqtt.url"},
      {{"--mqtt.url=mqtt://127.0.0.1:0"}, "mqtt.url"},
      {{"--mqtt.url=mqtt://127.0.0.1:99999"}, "mqtt.url"},
      {{"--mqtt.url=mqtt://127.0.0.1:port"}, "mqtt.url"},
      {{"--mqtt.url=mqtt://user:pw@127.0.0.1"}, "mqtt.url"},
      {{"--mqtt.url=mqtt://127.0.0.1/topic"}, "mqtt.url"},
      {{"--mqtt.url=mqtt://[::1"}, "mqtt.url"},
      {{kUrl, "--mqtt.password_file=" + path("password")},
       "mqtt.password_file needs mqtt.username"},
      {{kUrl, "--mqtt.username=u", "--mqtt.password_file=" + missing}, "mqtt.password_file"},
      {{kUrl, "--mqtt.username=u", "--mqtt.password_file=" + directory}, "mqtt.password_file"},
      {{kUrl, "--mqtt.username=u", "--mqtt.password_file=" + path("empty-first-line")},
       "mqtt.password_file"},
      {{kUrl, "--mqtt.ca_file=" + path("ca.pem")}, "mqtt.ca_file needs an mqtts:// URL"},
      {{"--mqtt.url=mqtts://127.0.0.1", "--mqtt.ca_file=" + missing}, "mqtt.ca_file"},
      {{"--mqtt.url=mqtts://127.0.0.1", "--mqtt.ca_file=" + directory}, "mqtt.ca_file"},
      {{"--mqtt.username=u"}, "need mqtt.url"},
      {{"--mqtt.ca_file=" + path("ca.pem")}, "need mqtt.url"},
      {{kUrl, "--mqtt.topic_prefix=windlog/+/x"}, "mqtt.topic_prefix"},
      {{kUrl, "--mqtt.topic_prefix=windlog/#"}, "mqtt.topic_prefix"},
      {{kUrl, "--mqtt.topic_prefix=wind+log"}, "mqtt.topic_prefix"},
      {{kUrl, "--mqtt.topic_prefix=/windlog"}, "mqtt.topic_prefix"},
      {{kUrl, "--mqtt.topic_prefix=windlog/"}, "mqtt.topic_prefix"},
      {{kUrl, "--mqtt.topic_prefix=windlog//roof"}, "mqtt.topic_prefix"},
      {{kUrl, "--mqtt.topic_prefix=" + std::string(201, 'w')}, "mqtt.topic_prefix"},
      {{kUrl, "--mqtt.topic_prefix=windlog/\x01"}, "mqtt.topic_prefix"},
      {{kUrl, "--mqtt.topic_prefix=windlog/\xff"}, "mqtt.topic_prefix"},
      {{kUrl, "--mqtt.discovery_prefix=home#"}, "mqtt.discovery_prefix"},
      // The default prefix follows the station, and the message says so.
      {{kUrl, "--site.station=north+south"}, "(it follows site.station)"},
      {{kUrl, "--mqtt.reconnect_min_s=5", "--mqtt.reconnect_max_s=1"}, "mqtt.reconnect_min_s"},
      {{kUrl, "--mqtt.reconnect_min_s=0"}, "mqtt.reconnect_min_s"},
      {{kUrl, "--mqtt.qos=2"}, "mqtt.qos"},
      {{kUrl, "--mqtt.qos=-1"}, "mqtt.qos"},
      {{kUrl, "--mqtt.queue_messages=0"}, "mqtt.queue_messages"},
      {{kUrl, "--mqtt.max_inflight=0"}, "mqtt.max_inflight"},
      {{kUrl, "--mqtt.keepalive_s=1"}, "mqtt.keepalive_s"},
      {{kUrl, "--mqtt.discovery=maybe"}, "mqtt.discovery"},
  };
  for (const auto& c : cases) {
    auto inv = parse(c.args);
    ASSERT_FALSE(inv) << c.names << " accepted: " << c.args.back();
    EXPECT_NE(inv.error().message.find(c.names), std::string::npos)
        << c.names << ": " << inv.error().message;
  }
}

// A NUL cannot reach a prefix from the command line (argv strings end at it), but it can from
// a config file; MQTT forbids U+0000 in a topic name.
TEST_F(MqttOptionsTest, ANulInAPrefixFromTheConfigFileIsRefused) {
  for (const char* key : {"topic_prefix", "discovery_prefix"}) {
    std::string text = "[mqtt]\nurl = mqtt://127.0.0.1\n";
    text += std::string(key) + " = windlog/ro";
    text.push_back('\0');
    text += "of\n";
    auto c = parse_config_text(text, kWebRoot);
    ASSERT_FALSE(c) << key << " with a NUL accepted";
    EXPECT_NE(c.error().message.find(std::string("mqtt.") + key), std::string::npos)
        << c.error().message;
    // Refused for the NUL itself, not for a value cut short at it.
    EXPECT_NE(c.error().message.find("contains NUL"), std::string::npos) << c.error().message;
  }
}

TEST_F(MqttOptionsTest, DefaultsFollowTheStationAndTheClientGetsTheResolvedValues) {
  auto inv = parse({kUrl, "--site.station=roof"});
  ASSERT_TRUE(inv) << inv.error().message;
  const MqttOptions& m = inv->config.mqtt;
  EXPECT_TRUE(m.enabled());
  EXPECT_EQ(m.topic_prefix, "windlog/roof");
  EXPECT_EQ(m.discovery_prefix, "homeassistant");
  EXPECT_TRUE(m.discovery);
  const mqtt::ClientOptions& c = m.client;
  EXPECT_FALSE(c.url.tls);
  EXPECT_EQ(c.url.host, "127.0.0.1");
  EXPECT_EQ(c.url.port, 1883);
  EXPECT_EQ(c.client_id, "windlogd-roof");
  EXPECT_EQ(c.qos, 1);
  EXPECT_EQ(c.queue_messages, 1000);
  EXPECT_EQ(c.max_inflight, 20);
  EXPECT_TRUE(c.username.empty());
  EXPECT_TRUE(c.password.empty());
  ASSERT_TRUE(c.will.has_value());
  EXPECT_EQ(c.will->topic, "windlog/roof/status");
  EXPECT_EQ(c.will->payload, "offline");
  EXPECT_TRUE(c.will->retain);
}

TEST_F(MqttOptionsTest, GivenValuesReachTheClient) {
  auto inv = parse({"--mqtt.url=mqtts://[::1]", "--mqtt.username=station",
                    "--mqtt.password_file=" + path("password"), "--mqtt.ca_file=" + path("ca.pem"),
                    "--mqtt.topic_prefix=sites/roof", "--mqtt.client_id=roof-1", "--mqtt.qos=0",
                    "--mqtt.queue_messages=8", "--mqtt.max_inflight=2", "--mqtt.keepalive_s=5",
                    "--mqtt.reconnect_min_s=0.1", "--mqtt.reconnect_max_s=0.5"});
  ASSERT_TRUE(inv) << inv.error().message;
  const mqtt::ClientOptions& c = inv->config.mqtt.client;
  EXPECT_TRUE(c.url.tls);
  EXPECT_EQ(c.url.host, "::1");
  EXPECT_EQ(c.url.port, 8883);
  EXPECT_EQ(c.username, "station");
  EXPECT_EQ(c.password, "s3cret");  // the first line, without its CR LF
  EXPECT_EQ(c.ca_file, path("ca.pem"));
  EXPECT_EQ(c.client_id, "roof-1");
  EXPECT_EQ(c.qos, 0);
  EXPECT_EQ(c.queue_messages, 8);
  EXPECT_EQ(c.max_inflight, 2);
  EXPECT_EQ(c.keepalive_s, 5);
  EXPECT_EQ(c.reconnect_min_s, 0.1);
  EXPECT_EQ(c.reconnect_max_s, 0.5);
  ASSERT_TRUE(c.will.has_value());
  EXPECT_EQ(c.will->topic, "sites/roof/status");
}

TEST_F(MqttOptionsTest, TheConfigFileSectionIsReadLikeTheFlags) {
  auto c = parse_config_text(
      "[site]\nstation = mast\n[mqtt]\nurl = mqtt://broker.local:1884\ndiscovery = false\n"
      "discovery_prefix = ha\nretain_state = false\n",
      kWebRoot);
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->mqtt.client.url.host, "broker.local");
  EXPECT_EQ(c->mqtt.client.url.port, 1884);
  EXPECT_EQ(c->mqtt.topic_prefix, "windlog/mast");
  EXPECT_FALSE(c->mqtt.discovery);
  EXPECT_FALSE(c->mqtt.retain_state);
  EXPECT_EQ(c->mqtt.discovery_prefix, "ha");
}

// Without mqtt.url nothing is published, so a station name that makes no valid topic prefix
// must not stop a station that does not use MQTT (it did before MQTT existed).
TEST_F(MqttOptionsTest, WithoutAUrlTheStationNeedNotMakeAValidPrefix) {
  for (const char* station : {"north+south", "roof/", "#1"}) {
    auto inv = parse({std::string("--site.station=") + station});
    ASSERT_TRUE(inv) << station << ": " << inv.error().message;
    EXPECT_FALSE(inv->config.mqtt.enabled());
  }
  // A prefix given explicitly is still checked, so that a typo shows before the URL is set.
  auto given = parse({"--mqtt.topic_prefix=windlog/#"});
  ASSERT_FALSE(given);
  EXPECT_NE(given.error().message.find("mqtt.topic_prefix"), std::string::npos);
}

}  // namespace
}  // namespace windlog::daemon
