// The publisher's bounds without any broker: a loopback port nobody listens on refuses every
// connection, so every message stays queued and the queue bound alone decides what is kept.
#include "mqtt/publisher.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace windlog::mqtt {
namespace {

using namespace std::chrono_literals;

// A loopback port that is closed: bound and released, so nothing listens on it for a while.
std::uint16_t closed_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

ClientOptions unreachable(int queue) {
  ClientOptions o;
  o.url.host = "127.0.0.1";
  o.url.port = closed_port();
  o.client_id = "publisher-test";
  o.queue_messages = queue;
  o.reconnect_min_s = 0.05;
  o.reconnect_max_s = 0.1;
  return o;
}

bool eventually(const std::function<bool()>& ok) {
  for (int i = 0; i < 200; ++i) {
    if (ok()) return true;
    std::this_thread::sleep_for(10ms);
  }
  return ok();
}

TEST(MqttPublisher, AFullQueueDropsTheOldestAndCountsIt) {
  auto pub = Publisher::start(unreachable(8), {});
  ASSERT_TRUE(pub) << pub.error();
  for (int i = 0; i < 50; ++i) (*pub)->publish("t/sample", std::to_string(i));
  const PublisherStatus s = (*pub)->status();
  EXPECT_EQ(s.enqueued, 50u);
  EXPECT_EQ(s.queued, 8u);
  EXPECT_EQ(s.dropped, 42u);
  EXPECT_EQ(s.published, 0u);
  EXPECT_FALSE(s.connected);
}

TEST(MqttPublisher, RetainedTopicsAreNotQueuedAndNeverDropped) {
  auto pub = Publisher::start(unreachable(2), {});
  ASSERT_TRUE(pub) << pub.error();
  for (int i = 0; i < 100; ++i) (*pub)->retain("t/state", std::to_string(i));
  const PublisherStatus s = (*pub)->status();
  EXPECT_EQ(s.queued, 0u);
  EXPECT_EQ(s.dropped, 0u);
}

TEST(MqttPublisher, RetriesARefusedConnectionAndSaysWhy) {
  std::mutex lines_mutex;
  std::vector<std::string> lines;
  auto pub = Publisher::start(unreachable(8), [&](LogLevel, const std::string& line) {
    std::lock_guard lock(lines_mutex);
    lines.push_back(line);
  });
  ASSERT_TRUE(pub) << pub.error();
  ASSERT_TRUE(eventually([&] { return (*pub)->status().connect_failures >= 3; }));
  const PublisherStatus s = (*pub)->status();
  EXPECT_EQ(s.state, "retrying");
  EXPECT_EQ(s.connects, 0u);
  EXPECT_NE(s.last_error.find("127.0.0.1"), std::string::npos) << s.last_error;
  (*pub)->stop();
  EXPECT_EQ((*pub)->status().state, "stopped");
  std::lock_guard lock(lines_mutex);
  ASSERT_FALSE(lines.empty());
  EXPECT_NE(lines.front().find("retrying in"), std::string::npos) << lines.front();
}

TEST(MqttPublisher, PublishFromManyThreadsKeepsTheCountsWhole) {
  auto pub = Publisher::start(unreachable(1000), {});
  ASSERT_TRUE(pub) << pub.error();
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&] {
      for (int i = 0; i < 500; ++i) (*pub)->publish("t/x", "p");
    });
  }
  for (auto& t : threads) t.join();
  const PublisherStatus s = (*pub)->status();
  EXPECT_EQ(s.enqueued, 2000u);
  EXPECT_EQ(s.queued + s.dropped, 2000u);
  EXPECT_EQ(s.queued, 1000u);
}

}  // namespace
}  // namespace windlog::mqtt
