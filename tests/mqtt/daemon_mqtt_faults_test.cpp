// windlogd against a broker that fails: killed and restarted, stopped (SIGSTOP) behind a
// subscriber that reads nothing, refusing the credentials; and --check-config refusing the MQTT
// options it cannot use. SQLite stays the record throughout: MQTT never stalls ingest.
#include <gtest/gtest.h>

#include "mqtt/subscriber.hpp"
#include "store/store.hpp"
#include "tests/broker.hpp"
#include "tests/mqtt/daemon_mqtt_support.hpp"

namespace windlog::tests {
namespace {

using nlohmann::json;

// /api/status, with the answer bounded by timeout.
std::optional<json> status_of(const Station& st, std::chrono::milliseconds timeout = 3s) {
  auto r = http_get(st.port, "/api/status", timeout);
  if (!r || r->status != 200) return std::nullopt;
  auto j = json::parse(r->body, nullptr, false);
  if (j.is_discarded() || !j.contains("mqtt")) return std::nullopt;
  return j;
}

std::uint64_t mqtt_count(const json& status, const char* key) {
  return status["mqtt"].value(key, std::uint64_t{0});
}

std::optional<std::int64_t> t_ms_of(const Heard& h) {
  auto j = json::parse(h.payload, nullptr, false);
  if (!j.is_object() || !j["t_ms"].is_number_integer()) return std::nullopt;
  return j["t_ms"].get<std::int64_t>();
}

// Until listener hears a sample stamped after t_ms.
bool hears_sample_after(Listener& listener, const std::string& topic, std::int64_t t_ms,
                        std::chrono::milliseconds timeout) {
  return listener
      .wait_for(topic, timeout, [&](const Heard& h) { return t_ms_of(h).value_or(0) > t_ms; })
      .has_value();
}

TEST(MqttDaemon, BrokerRestartLosesNoSampleAndRepublishesTheRetainedState) {
  TempDir tmp;
  Broker broker;
  ASSERT_TRUE(broker.start(tmp.path())) << broker.log();
  const std::string prefix = "windlog/rs1";
  Listener live(broker.url(), {prefix + "/sample"}, "live");
  Station st;
  ASSERT_TRUE(st.start(tmp.path(), kSimArgs, daemon_args(broker, "rs1"))) << st.daemon_log();
  ASSERT_TRUE(wait_until([&] { return live.on(prefix + "/sample").size() >= 10; }, 10s))
      << st.daemon_log();

  broker.kill();
  std::optional<json> s = status_of(st);
  ASSERT_TRUE(s);
  const auto samples_at_kill = (*s)["samples"].get<std::int64_t>();
  const auto committed_at_kill = (*s)["store"]["samples_committed"].get<std::int64_t>();
  // During the outage the station records on: 2 s of samples, committed by the store.
  bool queued_seen = false;
  ASSERT_TRUE(wait_until(
      [&] {
        s = status_of(st);
        if (!s) return false;
        queued_seen = queued_seen || mqtt_count(*s, "queued") > 0;
        return !(*s)["mqtt"].value("connected", true) &&
               (*s)["samples"].get<std::int64_t>() >= samples_at_kill + 40 &&
               (*s)["store"]["samples_committed"].get<std::int64_t>() >= committed_at_kill + 20;
      },
      6s, 100ms))
      << (s ? s->dump() : "no status") << "\n"
      << st.daemon_log();
  EXPECT_TRUE(queued_seen) << "samples published during the outage must wait in the queue";
  EXPECT_GE(mqtt_count(*s, "disconnects"), 1u);

  ASSERT_TRUE(broker.restart()) << broker.log();
  ASSERT_TRUE(wait_until(
      [&] {
        s = status_of(st);
        return s && (*s)["mqtt"].value("connected", false) && mqtt_count(*s, "connects") >= 2;
      },
      10s, 100ms))
      << (s ? s->dump() : "no status") << "\n"
      << st.daemon_log();
  const auto published_at_reconnect = mqtt_count(*s, "published");
  const auto last_ms_at_reconnect = (*s)["last_sample_ms"].get<std::int64_t>();
  EXPECT_TRUE(hears_sample_after(live, prefix + "/sample", last_ms_at_reconnect, 10s))
      << "no new sample heard after the restart";
  EXPECT_TRUE(wait_until(
      [&] {
        s = status_of(st);
        return s && mqtt_count(*s, "published") >= published_at_reconnect + 10;
      },
      5s));

  // persistence is off, so only the daemon's republish can have put these back.
  Listener late(broker.url(), {"homeassistant/#", prefix + "/status", prefix + "/state"}, "late");
  ASSERT_TRUE(late.wait_for(prefix + "/state", 5s)) << broker.log();
  // The first copy is the retained one; later ones come live with each sample.
  EXPECT_TRUE(late.on(prefix + "/state").front().retained);
  std::size_t configs = 0;
  for (const Heard& h : late.heard()) {
    if (h.topic.starts_with("homeassistant/")) configs += h.retained && !h.payload.empty();
  }
  EXPECT_EQ(configs, kDiscoveryConfigs);
  auto online = late.wait_for(prefix + "/status", 2s);
  ASSERT_TRUE(online);
  EXPECT_EQ(online->payload, "online");

  s = status_of(st);
  ASSERT_TRUE(s);
  const auto samples_before_stop = (*s)["samples"].get<std::size_t>();
  st.daemon->signal(SIGTERM);
  ASSERT_EQ(st.daemon->wait_exit(10s), 0) << st.daemon_log();
  std::vector<std::int64_t> t_ms;
  for (const auto& [t, row] : read_store(st.db).samples) t_ms.push_back(t);
  ASSERT_GE(t_ms.size(), samples_before_stop);
  for (std::size_t k = 1; k < t_ms.size(); ++k) {
    ASSERT_EQ(t_ms[k] - t_ms[k - 1], kFramePeriodMs) << "gap after sample " << k - 1;
  }
}

TEST(MqttDaemon, APausedBrokerBoundsQueueAndInflightWhileIngestGoesOn) {
  TempDir tmp;
  Broker broker;
  ASSERT_TRUE(broker.start(tmp.path())) << broker.log();
  const std::string prefix = "windlog/sl1";
  Station st;
  ASSERT_TRUE(
      st.start(tmp.path(), kSimArgs,
               daemon_args(broker, "sl1",
                           {"--mqtt.queue_messages=8", "--mqtt.max_inflight=2", "--mqtt.qos=1"})))
      << st.daemon_log();
  // A QoS 1 subscriber that reads until it holds a subscription, then never again.
  mqtt::ClientOptions o;
  o.url = *mqtt::parse_broker_url(broker.url());
  o.client_id = "stalled";
  o.qos = 1;
  auto stalled = mqtt::Subscriber::create(o, {prefix + "/#"}, {});
  ASSERT_TRUE(stalled) << stalled.error();
  const auto subscribed_by = std::chrono::steady_clock::now() + 5s;
  while ((*stalled)->status().messages == 0 && std::chrono::steady_clock::now() < subscribed_by) {
    (*stalled)->run_for(100ms, [](const mqtt::ReceivedMessage&) {});
  }
  ASSERT_GT((*stalled)->status().messages, 0u);

  std::optional<json> s;
  ASSERT_TRUE(wait_until(
      [&] {
        s = status_of(st);
        return s && (*s)["mqtt"].value("connected", false) && mqtt_count(*s, "published") >= 20;
      },
      10s, 100ms))
      << (s ? s->dump() : "no status") << "\n"
      << st.daemon_log();
  EXPECT_EQ((*s)["mqtt"]["queue_limit"], 8);
  EXPECT_EQ((*s)["mqtt"]["inflight_limit"], 2);

  broker.pause();
  s = status_of(st);
  ASSERT_TRUE(s);
  const auto samples_at_pause = (*s)["samples"].get<std::int64_t>();
  const auto published_at_pause = mqtt_count(*s, "published");
  std::uint64_t dropped_midway = 0;
  const auto paused_at = std::chrono::steady_clock::now();
  int polls = 0;
  while (std::chrono::steady_clock::now() - paused_at < 3s) {
    // Each answer within 2 s: the loop that serves HTTP is never held up by the broker.
    s = status_of(st, 2s);
    ASSERT_TRUE(s) << "no /api/status answer while the broker is stopped";
    ++polls;
    EXPECT_LE(mqtt_count(*s, "queued"), 8u);
    EXPECT_LE(mqtt_count(*s, "inflight"), 2u);
    if (std::chrono::steady_clock::now() - paused_at < 1500ms) {
      dropped_midway = mqtt_count(*s, "dropped");
    }
    std::this_thread::sleep_for(200ms);
  }
  EXPECT_GE(polls, 5);
  WsClient ws;
  ASSERT_TRUE(ws.connect(st.port));
  EXPECT_TRUE(ws.read_json("hello", 2s)) << "the WebSocket must answer while the broker is stopped";
  s = status_of(st);
  ASSERT_TRUE(s);
  const auto dropped_at_end = mqtt_count(*s, "dropped");
  EXPECT_GT(dropped_midway, 0u);
  EXPECT_GT(dropped_at_end, dropped_midway) << "the queue stays full and drops its oldest";
  EXPECT_EQ(mqtt_count(*s, "queued"), 8u);
  EXPECT_EQ(mqtt_count(*s, "inflight"), 2u);
  // At most the window's acknowledgements were already on their way when the broker stopped.
  EXPECT_LE(mqtt_count(*s, "published"), published_at_pause + 2);
  EXPECT_GE((*s)["samples"].get<std::int64_t>(), samples_at_pause + 40) << "ingest stalled";
  EXPECT_TRUE((*s)["mqtt"].value("connected", false)) << "a stopped broker keeps the connection";

  broker.resume();
  ASSERT_TRUE(wait_until(
      [&] {
        s = status_of(st);
        return s && mqtt_count(*s, "published") >= published_at_pause + 20;
      },
      10s, 100ms))
      << (s ? s->dump() : "no status") << "\n"
      << st.daemon_log();
  Listener after(broker.url(), {prefix + "/sample"}, "after");
  EXPECT_TRUE(after.wait_for(prefix + "/sample", 5s)) << "nothing published after the resume";
}

TEST(MqttDaemon, AWrongPasswordIsAuthFailedWhileTheStationRecords) {
  TempDir tmp;
  Broker broker;
  ASSERT_TRUE(broker.start(tmp.path(), {.user = "windlog", .password = "s3cret"})) << broker.log();
  const fs::path password = tmp.path() / "password";
  std::ofstream(password) << "wrong\n";
  Station st;
  ASSERT_TRUE(st.start(
      tmp.path(), kSimArgs,
      daemon_args(broker, "a1",
                  {"--mqtt.username=windlog", "--mqtt.password_file=" + password.string()})))
      << st.daemon_log();
  std::optional<json> s;
  // A refusal is retried at the backoff's ceiling (0.5 s here): two within the timeout.
  ASSERT_TRUE(wait_until(
      [&] {
        s = status_of(st);
        return s && (*s)["mqtt"]["state"] == "auth_failed" &&
               mqtt_count(*s, "auth_failures") >= 2 && (*s)["samples"].get<int>() >= 20;
      },
      10s, 100ms))
      << (s ? s->dump() : "no status") << "\n"
      << st.daemon_log();
  EXPECT_FALSE((*s)["mqtt"].value("connected", true));
  EXPECT_EQ(mqtt_count(*s, "connects"), 0u);
  EXPECT_GE(mqtt_count(*s, "connect_failures"), mqtt_count(*s, "auth_failures"));
  const std::string last_error = (*s)["mqtt"].value("last_error", "");
  EXPECT_NE(last_error.find("not authorised"), std::string::npos) << last_error;
  EXPECT_TRUE(st.daemon->running());
  const std::string log = st.daemon_log();
  const auto line_at = log.find("refused the connection");
  ASSERT_NE(line_at, std::string::npos) << log;
  const std::string line = log.substr(log.rfind('\n', line_at) + 1,
                                      log.find('\n', line_at) - log.rfind('\n', line_at) - 1);
  EXPECT_NE(line.find("mqtt"), std::string::npos) << line;
  EXPECT_NE(line.find("not authorised"), std::string::npos) << line;
  // The same refusal again is not news: one line for the streak, not one per retry.
  EXPECT_EQ(log.find("refused the connection", line_at + 1), std::string::npos) << log;
}

TEST(MqttDaemon, TheRightPasswordConnectsAndPublishes) {
  TempDir tmp;
  Broker broker;
  ASSERT_TRUE(broker.start(tmp.path(), {.user = "windlog", .password = "s3cret"})) << broker.log();
  const fs::path password = tmp.path() / "password";
  std::ofstream(password) << "s3cret\n";
  Listener heard(broker.url(), {"windlog/a2/sample"}, "heard", "windlog", "s3cret");
  Station st;
  ASSERT_TRUE(st.start(
      tmp.path(), kSimArgs,
      daemon_args(broker, "a2",
                  {"--mqtt.username=windlog", "--mqtt.password_file=" + password.string()})))
      << st.daemon_log();
  ASSERT_TRUE(wait_until([&] { return heard.on("windlog/a2/sample").size() >= 10; }, 10s))
      << st.daemon_log() << broker.log();
  auto s = status_of(st);
  ASSERT_TRUE(s);
  EXPECT_EQ((*s)["mqtt"]["state"], "connected");
  EXPECT_EQ(mqtt_count(*s, "auth_failures"), 0u);
  EXPECT_EQ(mqtt_count(*s, "connects"), 1u);
}

TEST(MqttDaemon, CheckConfigRefusesUnusableMqttOptionsNamingThem) {
  TempDir tmp;
  const std::string url = "--mqtt.url=mqtt://127.0.0.1:1883";
  const std::string missing = (tmp.path() / "missing").string();
  const fs::path password = tmp.path() / "password";
  std::ofstream(password) << "s3cret\n";
  struct Case {
    std::vector<std::string> args;
    int exit_code;
    std::string says;
  };
  const std::vector<Case> cases = {
      {{"--mqtt.url=mqtt//127.0.0.1"}, 2, "mqtt.url"},
      {{"--mqtt.url=mqtt://127.0.0.1:70000"}, 2, "mqtt.url"},
      {{url, "--mqtt.username=u", "--mqtt.password_file=" + missing}, 2, "mqtt.password_file"},
      // root can read a file of mode 000; a directory cannot be read by anyone.
      {{url, "--mqtt.username=u", "--mqtt.password_file=" + tmp.path().string()},
       2,
       "mqtt.password_file"},
      {{"--mqtt.url=mqtts://127.0.0.1", "--mqtt.ca_file=" + missing}, 2, "mqtt.ca_file"},
      {{url, "--mqtt.topic_prefix=windlog/+"}, 2, "mqtt.topic_prefix"},
      {{url, "--mqtt.topic_prefix=windlog/#"}, 2, "mqtt.topic_prefix"},
      {{url, "--mqtt.username=u", "--mqtt.password_file=" + password.string(),
        "--mqtt.topic_prefix=sites/roof"},
       0,
       "configuration ok"},
  };
  int n = 0;
  for (const Case& c : cases) {
    std::vector<std::string> argv{kWindlogd, "--config", "/dev/null", "--check-config"};
    argv.insert(argv.end(), c.args.begin(), c.args.end());
    const fs::path log = tmp.path() / ("check-" + std::to_string(n++) + ".log");
    Process p(argv, log);
    const auto code = p.wait_exit(10s);
    ASSERT_TRUE(code.has_value()) << c.says;
    EXPECT_EQ(*code, c.exit_code) << c.args.back() << ": " << read_file(log);
    EXPECT_NE(read_file(log).find(c.says), std::string::npos) << read_file(log);
  }
}

}  // namespace
}  // namespace windlog::tests
