// The test broker itself: it starts, carries a retained message to a late subscriber, and comes
// back on the same port after a kill.
#include <gtest/gtest.h>

#include <mosquitto.h>

#include "mqtt/publisher.hpp"
#include "tests/broker.hpp"

namespace windlog::tests {
namespace {

TEST(MqttBroker, PublisherToListenerRoundTripWithRetainedStateAcrossARestart) {
  TempDir dir;
  Broker broker;
  ASSERT_TRUE(broker.start(dir.path())) << broker.log();
  mqtt::ClientOptions o;
  o.url = *mqtt::parse_broker_url(broker.url());
  o.client_id = "fixture-pub";
  o.reconnect_min_s = 0.1;
  o.reconnect_max_s = 0.3;
  o.will = mqtt::Will{"fx/status", "offline", true};
  auto pub = mqtt::Publisher::start(o, {});
  ASSERT_TRUE(pub) << pub.error();
  (*pub)->retain("fx/state", R"({"n":1})");
  (*pub)->publish("fx/sample", "s1");
  // online, the state and the sample acknowledged before anyone listens: a late subscriber.
  ASSERT_TRUE(wait_until([&] { return (*pub)->status().published >= 3; }, 10s));
  Listener late(broker.url(), {"fx/#"});
  auto state = late.wait_for("fx/state", 10s);
  ASSERT_TRUE(state);
  EXPECT_TRUE(state->retained);
  EXPECT_EQ(state->payload, R"({"n":1})");
  auto status = late.wait_for("fx/status", 10s);
  ASSERT_TRUE(status);
  EXPECT_EQ(status->payload, "online");

  ASSERT_TRUE(broker.restart()) << broker.log();
  // persistence is off: only the publisher's republish can bring the state back.
  ASSERT_TRUE(wait_until([&] { return (*pub)->status().connects >= 2; }, 15s));
  Listener after(broker.url(), {"fx/state"}, "fixture-after");
  auto again = after.wait_for("fx/state", 10s);
  ASSERT_TRUE(again);
  EXPECT_TRUE(again->retained);
  (*pub)->stop();
  EXPECT_EQ((*pub)->status().state, "stopped");
  Listener last(broker.url(), {"fx/status"}, "fixture-last");
  auto offline = last.wait_for("fx/status", 10s);
  ASSERT_TRUE(offline);
  EXPECT_EQ(offline->payload, "offline");
}

}  // namespace
}  // namespace windlog::tests

namespace windlog::tests {
namespace {

// At QoS 0 libmosquitto can report a message written before mosquitto_publish() returns; the
// in-flight window must still empty, or a QoS 0 station would stall after max_inflight messages.
TEST(MqttBroker, QosZeroKeepsTheInflightWindowMoving) {
  TempDir dir;
  Broker broker;
  ASSERT_TRUE(broker.start(dir.path())) << broker.log();
  Listener listener(broker.url(), {"q0/#"}, "q0-listener");
  ASSERT_TRUE(wait_until([&] { return listener.connected(); }, 10s));
  mqtt::ClientOptions o;
  o.url = *mqtt::parse_broker_url(broker.url());
  o.client_id = "q0-pub";
  o.qos = 0;
  o.max_inflight = 2;
  auto pub = mqtt::Publisher::start(o, {});
  ASSERT_TRUE(pub) << pub.error();
  constexpr int kMessages = 200;
  for (int i = 0; i < kMessages; ++i) (*pub)->publish("q0/sample", std::to_string(i));
  ASSERT_TRUE(wait_until([&] { return listener.on("q0/sample").size() == kMessages; }, 10s))
      << listener.on("q0/sample").size() << " heard; " << (*pub)->status().inflight << " in flight";
  const auto s = (*pub)->status();
  EXPECT_EQ(s.published, static_cast<std::uint64_t>(kMessages));
  EXPECT_EQ(s.inflight, 0u);
  EXPECT_EQ(s.dropped, 0u);
}

}  // namespace
}  // namespace windlog::tests
