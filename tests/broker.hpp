#pragma once
// A real mosquitto broker for tests, on a free loopback port, with a config the test writes,
// and an MQTT client that records what it hears. Contract as in harness.hpp: every wait is
// bounded; nothing throws on a network error.

#include <chrono>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "mqtt/subscriber.hpp"
#include "tests/harness.hpp"

namespace windlog::tests {

struct BrokerOptions {
  // With a user, anonymous clients are refused and this user/password is the only login.
  std::string user, password;
  int max_inflight = 20;          // the broker's own window towards each subscriber
  int max_queued_messages = 100;  // per subscriber
};

class Broker {
 public:
  // Writes dir/mosquitto.conf and starts /usr/sbin/mosquitto; true once it accepts TCP.
  bool start(const fs::path& dir, BrokerOptions options = {});
  // SIGKILL, then the same config and port again (true once it accepts TCP).
  void kill();
  bool restart();
  void pause();   // SIGSTOP: the connection stays up and nothing is read or acknowledged
  void resume();  // SIGCONT
  unsigned short port() const { return port_; }
  std::string url() const { return "mqtt://127.0.0.1:" + std::to_string(port_); }
  std::string log() const;
  ~Broker();

 private:
  bool launch();
  fs::path dir_;
  unsigned short port_ = 0;
  std::unique_ptr<Process> process_;
};

// One message as heard.
struct Heard {
  std::string topic, payload;
  bool retained = false;
};

// Subscribes to filters and records every message, on a thread of its own. With a username it
// logs in (a broker started with BrokerOptions::user refuses anonymous clients).
class Listener {
 public:
  explicit Listener(const std::string& url, std::vector<std::string> filters,
                    const std::string& client_id = "windlog-test-listener",
                    const std::string& username = {}, const std::string& password = {});
  ~Listener();
  std::vector<Heard> heard() const;
  // The messages on topic so far.
  std::vector<Heard> on(const std::string& topic) const;
  // Waits until some message on topic satisfies ok (or any, without ok); the latest one.
  std::optional<Heard> wait_for(const std::string& topic, std::chrono::milliseconds timeout,
                                const std::function<bool(const Heard&)>& ok = {});
  bool connected() const;

 private:
  mutable std::mutex mutex_;
  std::vector<Heard> heard_;
  std::unique_ptr<mqtt::Subscriber> sub_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> connected_{false};
  std::thread thread_;
};

}  // namespace windlog::tests
