// windlogd publishing to a real mosquitto on loopback (docs/mqtt.md): what it publishes is what
// it stored, Home Assistant's discovery configs are retained and well formed (and cleared when
// discovery is off), and the station reads "offline" however the daemon ends.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <regex>
#include <set>

#include "store/store.hpp"
#include "tests/broker.hpp"
#include "tests/mqtt/daemon_mqtt_support.hpp"

namespace windlog::tests {
namespace {

using nlohmann::json;

std::optional<json> mqtt_status(const Station& st) {
  auto s = get_json(st.port, "/api/status");
  if (!s || !s->contains("mqtt")) return std::nullopt;
  return (*s)["mqtt"];
}

// Until the daemon's publisher has had at least n messages acknowledged.
bool published_at_least(const Station& st, std::uint64_t n, std::chrono::milliseconds timeout) {
  return wait_until(
      [&] {
        auto m = mqtt_status(st);
        return m && m->value("connected", false) && m->value("published", 0u) >= n;
      },
      timeout, 100ms);
}

json parse_object(const std::string& text) {
  auto j = json::parse(text, nullptr, false);
  return j.is_object() ? j : json();
}

std::vector<Heard> with_prefix(const std::vector<Heard>& all, const std::string& prefix) {
  std::vector<Heard> out;
  for (const auto& h : all) {
    if (h.topic.starts_with(prefix)) out.push_back(h);
  }
  return out;
}

bool heard_payload(Listener& l, const std::string& topic, const std::string& payload,
                   std::chrono::milliseconds timeout) {
  return l.wait_for(topic, timeout, [&](const Heard& h) { return h.payload == payload; })
      .has_value();
}

TEST(MqttDaemon, PublishedSamplesAreTheStoredOnesAndStateAndEventsArrive) {
  TempDir tmp;
  Broker broker;
  ASSERT_TRUE(broker.start(tmp.path())) << broker.log();
  const std::string prefix = "windlog/rt1";
  Listener heard(broker.url(), {prefix + "/#"});
  ASSERT_TRUE(wait_until([&] { return heard.connected(); }, 5s));
  Station st;
  ASSERT_TRUE(st.start(tmp.path(), kSimArgs, daemon_args(broker, "rt1"))) << st.daemon_log();
  ASSERT_TRUE(wait_until([&] { return heard.on(prefix + "/sample").size() >= 40; }, 10s))
      << st.daemon_log();
  st.daemon->signal(SIGTERM);
  ASSERT_EQ(st.daemon->wait_exit(10s), 0) << st.daemon_log();
  // "offline" is the publisher's last message and the broker keeps one client's order, so every
  // sample and state before it has arrived once it is heard.
  ASSERT_TRUE(heard_payload(heard, prefix + "/status", "offline", 5s)) << st.daemon_log();

  const Stored stored = read_store(st.db);
  ASSERT_GE(stored.samples.size(), 40u);
  std::set<std::int64_t> heard_t_ms;
  for (const Heard& h : heard.on(prefix + "/sample")) {
    const json p = parse_object(h.payload);
    ASSERT_TRUE(p.is_object()) << h.payload;
    EXPECT_FALSE(h.retained);
    EXPECT_EQ(p["windlog"], 1);
    EXPECT_EQ(p["station"], "rt1");
    EXPECT_EQ(p["session"], stored.session);
    const auto t_ms = p["t_ms"].get<std::int64_t>();
    const auto row = stored.samples.find(t_ms);
    ASSERT_NE(row, stored.samples.end()) << "heard a sample the store lacks: " << h.payload;
    // JSON numbers round-trip doubles exactly, and the store keeps the decoded double.
    EXPECT_EQ(p["wind_speed_m_s"].get<double>(), row->second.speed_ms) << h.payload;
    if (std::isnan(row->second.temp_c)) {
      EXPECT_TRUE(p["temperature_C"].is_null()) << h.payload;
    } else {
      EXPECT_EQ(p["temperature_C"].get<double>(), row->second.temp_c) << h.payload;
    }
    EXPECT_EQ(p["unit"], row->second.unit_code);
    EXPECT_EQ(p["flags"], row->second.flags);
    heard_t_ms.insert(t_ms);
  }
  // At QoS 1 with the broker up throughout, nothing stored went unpublished.
  EXPECT_EQ(heard_t_ms.size(), stored.samples.size());

  // The last state describes the last sample: speed, the 3 s gust and the count.
  const auto states = heard.on(prefix + "/state");
  ASSERT_FALSE(states.empty());
  const json state = parse_object(states.back().payload);
  ASSERT_TRUE(state.is_object()) << states.back().payload;
  const auto last = stored.samples.rbegin();
  EXPECT_EQ(state["session"], stored.session);
  EXPECT_EQ(state["t_ms"], last->first);
  EXPECT_EQ(state["wind_speed_m_s"].get<double>(), last->second.speed_ms);
  double gust_m_s = 0;
  auto it = stored.samples.rbegin();
  for (int k = 0; k < 3; ++k, ++it) gust_m_s = std::max(gust_m_s, it->second.speed_ms);
  EXPECT_EQ(state["wind_gust_m_s"].get<double>(), gust_m_s);
  EXPECT_EQ(state["samples"], stored.samples.size());
  EXPECT_EQ(state["site"]["station"], "rt1");
  for (const char* key : {"turbulence_intensity_pct", "model_age_s", "temperature_C"}) {
    EXPECT_TRUE(state.contains(key)) << key;
  }

  // Every event the store recorded was published, in the same order.
  std::vector<std::string> event_kinds;
  for (const Heard& h : heard.on(prefix + "/event")) {
    const json e = parse_object(h.payload);
    ASSERT_TRUE(e.is_object()) << h.payload;
    EXPECT_EQ(e["session"], stored.session);
    EXPECT_TRUE(e["t_ms"].is_number_integer()) << h.payload;
    EXPECT_TRUE(e["details"].is_object()) << h.payload;
    event_kinds.push_back(e["kind"].get<std::string>());
  }
  EXPECT_EQ(event_kinds, stored.event_kinds);
  EXPECT_NE(std::find(event_kinds.begin(), event_kinds.end(), "connect"), event_kinds.end());
}

// Home Assistant's MQTT sensor: a config at <prefix>/sensor/<node>/<object>/config with ids of
// [a-zA-Z0-9_-], a state topic and a value template that picks a field of its payload, a device
// with identifiers, availability, and a unit that its device class accepts.
TEST(MqttDaemon, RetainedDiscoveryConfigsMeetHomeAssistantsSensorSchema) {
  TempDir tmp;
  Broker broker;
  ASSERT_TRUE(broker.start(tmp.path())) << broker.log();
  const std::string station = "Roof North.2";  // not a valid id as it is
  const std::string prefix = "windlog/" + station;
  Station st;
  ASSERT_TRUE(st.start(tmp.path(), kSimArgs, daemon_args(broker, station))) << st.daemon_log();
  ASSERT_TRUE(published_at_least(st, 20, 10s)) << st.daemon_log();

  // Subscribed only now: whatever it hears was retained. The configs' filter comes first, so
  // every retained config has arrived once the retained state has.
  Listener late(broker.url(), {"homeassistant/#", prefix + "/state", prefix + "/status"}, "late");
  ASSERT_TRUE(late.wait_for(prefix + "/state", 5s)) << broker.log();
  const std::vector<Heard> configs = with_prefix(late.heard(), "homeassistant/");
  const json state = parse_object(late.on(prefix + "/state").back().payload);
  ASSERT_TRUE(state.is_object());
  ASSERT_TRUE(heard_payload(late, prefix + "/status", "online", 2s));

  const std::regex topic_re(R"(homeassistant/sensor/([a-zA-Z0-9_-]+)/([a-zA-Z0-9_-]+)/config)");
  const std::regex template_re(R"(\{\{\s*value_json\.([A-Za-z_][A-Za-z0-9_]*)\s*\}\})");
  const std::string degrees_c = "\u00B0C";  // UTF-8, as Home Assistant spells it
  const std::map<std::string, std::string> unit_of_class = {
      {"wind_speed", "m/s"}, {"temperature", degrees_c}, {"duration", "s"}};
  std::set<std::string> topics, unique_ids, nodes, identifiers, fields;
  for (const Heard& h : configs) {
    SCOPED_TRACE(h.topic);
    EXPECT_TRUE(h.retained);
    topics.insert(h.topic);
    std::smatch m;
    ASSERT_TRUE(std::regex_match(h.topic, m, topic_re));
    nodes.insert(m[1]);
    const json c = parse_object(h.payload);
    ASSERT_TRUE(c.is_object()) << h.payload;
    EXPECT_EQ(c.value("state_topic", ""), prefix + "/state");
    EXPECT_EQ(c.value("availability_topic", ""), prefix + "/status");
    EXPECT_EQ(c.value("payload_available", ""), "online");
    EXPECT_EQ(c.value("payload_not_available", ""), "offline");
    ASSERT_TRUE(c["unique_id"].is_string());
    unique_ids.insert(c["unique_id"].get<std::string>());
    ASSERT_TRUE(c["device"].is_object());
    ASSERT_TRUE(c["device"]["identifiers"].is_array());
    ASSERT_FALSE(c["device"]["identifiers"].empty());
    identifiers.insert(c["device"]["identifiers"].dump());
    const std::string tmpl = c.value("value_template", "");
    std::smatch field;
    ASSERT_TRUE(std::regex_match(tmpl, field, template_re)) << tmpl;
    fields.insert(field[1]);
    EXPECT_TRUE(state.contains(field[1].str()))
        << "state has no " << field[1] << ": " << state.dump();
    ASSERT_TRUE(c["unit_of_measurement"].is_string());
    if (c.contains("device_class")) {
      const auto unit = unit_of_class.find(c["device_class"].get<std::string>());
      ASSERT_NE(unit, unit_of_class.end()) << "unexpected device_class " << c["device_class"];
      EXPECT_EQ(c["unit_of_measurement"], unit->second);
    }
  }
  EXPECT_EQ(topics.size(), kDiscoveryConfigs);
  EXPECT_EQ(configs.size(), kDiscoveryConfigs);
  EXPECT_EQ(unique_ids.size(), kDiscoveryConfigs);
  EXPECT_EQ(nodes, std::set<std::string>{"Roof_North_2"});
  EXPECT_EQ(identifiers.size(), 1u) << "one device for all sensors";
  for (const char* f : {"wind_speed_m_s", "wind_gust_m_s"}) {
    EXPECT_TRUE(fields.count(f)) << f;
    EXPECT_TRUE(state[f].is_number()) << f << " after samples: " << state.dump();
  }
}

TEST(MqttDaemon, DiscoveryOffPublishesEmptyRetainedConfigsThatClearThem) {
  TempDir tmp;
  Broker broker;
  ASSERT_TRUE(broker.start(tmp.path())) << broker.log();
  const std::string prefix = "windlog/d1";
  fs::create_directories(tmp.path() / "on");
  fs::create_directories(tmp.path() / "off");
  {
    Station on;
    ASSERT_TRUE(on.start(tmp.path() / "on", kSimArgs, daemon_args(broker, "d1")))
        << on.daemon_log();
    ASSERT_TRUE(published_at_least(on, 10, 10s)) << on.daemon_log();
    on.daemon->signal(SIGTERM);
    ASSERT_EQ(on.daemon->wait_exit(10s), 0) << on.daemon_log();
  }
  // The first run's configs are retained: this listener hears them at once, then the second
  // run's empty payloads as they are published.
  Listener watch(broker.url(), {"homeassistant/#"}, "watch");
  ASSERT_TRUE(wait_until([&] { return watch.heard().size() >= kDiscoveryConfigs; }, 5s));
  for (const Heard& h : watch.heard()) {
    EXPECT_TRUE(h.retained) << h.topic;
    EXPECT_FALSE(h.payload.empty()) << h.topic;
  }
  Station off;
  ASSERT_TRUE(off.start(tmp.path() / "off", kSimArgs,
                        daemon_args(broker, "d1", {"--mqtt.discovery=false"})))
      << off.daemon_log();
  std::set<std::string> cleared;
  ASSERT_TRUE(wait_until(
      [&] {
        cleared.clear();
        for (const Heard& h : watch.heard()) {
          if (h.payload.empty()) cleared.insert(h.topic);
        }
        return cleared.size() == kDiscoveryConfigs;
      },
      10s))
      << cleared.size() << " configs cleared\n"
      << off.daemon_log();
  ASSERT_TRUE(published_at_least(off, 10, 5s));

  // Nothing is retained under the discovery prefix any more.
  Listener late(broker.url(), {"homeassistant/#", prefix + "/state"}, "late");
  ASSERT_TRUE(late.wait_for(prefix + "/state", 5s));
  EXPECT_TRUE(with_prefix(late.heard(), "homeassistant/").empty());
}

// The broker publishes the will when the connection drops without a DISCONNECT.
TEST(MqttDaemon, SigkillLeavesTheLastWillOfflineRetained) {
  TempDir tmp;
  Broker broker;
  ASSERT_TRUE(broker.start(tmp.path())) << broker.log();
  const std::string status = "windlog/k1/status";
  Listener watch(broker.url(), {status}, "watch");
  ASSERT_TRUE(wait_until([&] { return watch.connected(); }, 5s));
  Station st;
  ASSERT_TRUE(st.start(tmp.path(), kSimArgs, daemon_args(broker, "k1"))) << st.daemon_log();
  ASSERT_TRUE(heard_payload(watch, status, "online", 5s)) << st.daemon_log();
  ASSERT_TRUE(published_at_least(st, 10, 5s));
  st.daemon->signal(SIGKILL);
  ASSERT_TRUE(st.daemon->wait_exit(5s).has_value());
  ASSERT_TRUE(heard_payload(watch, status, "offline", 5s)) << broker.log();
  EXPECT_EQ(watch.on(status).back().payload, "offline");
  EXPECT_EQ(broker.log().find("Received DISCONNECT from windlogd-k1"), std::string::npos)
      << "a killed daemon cannot have disconnected cleanly";
  Listener late(broker.url(), {status}, "late");
  auto retained = late.wait_for(status, 5s);
  ASSERT_TRUE(retained);
  EXPECT_TRUE(retained->retained);
  EXPECT_EQ(retained->payload, "offline");
}

// A clean stop disconnects properly, so the broker drops the will: the daemon says "offline"
// itself, retained.
TEST(MqttDaemon, SigtermPublishesOfflineRetainedAndDisconnectsCleanly) {
  TempDir tmp;
  Broker broker;
  ASSERT_TRUE(broker.start(tmp.path())) << broker.log();
  const std::string status = "windlog/t1/status";
  Station st;
  ASSERT_TRUE(st.start(tmp.path(), kSimArgs, daemon_args(broker, "t1"))) << st.daemon_log();
  ASSERT_TRUE(published_at_least(st, 10, 10s)) << st.daemon_log();
  Listener online(broker.url(), {status}, "online");
  auto first = online.wait_for(status, 5s);
  ASSERT_TRUE(first);
  EXPECT_TRUE(first->retained);
  EXPECT_EQ(first->payload, "online");
  st.daemon->signal(SIGTERM);
  ASSERT_EQ(st.daemon->wait_exit(10s), 0) << st.daemon_log();
  ASSERT_TRUE(heard_payload(online, status, "offline", 5s)) << broker.log();
  EXPECT_TRUE(wait_until(
      [&] {
        return broker.log().find("Received DISCONNECT from windlogd-t1") != std::string::npos;
      },
      2s))
      << broker.log();
  Listener late(broker.url(), {status}, "late");
  auto retained = late.wait_for(status, 5s);
  ASSERT_TRUE(retained);
  EXPECT_TRUE(retained->retained);
  EXPECT_EQ(retained->payload, "offline");
}

}  // namespace
}  // namespace windlog::tests
