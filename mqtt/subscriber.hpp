#pragma once
// A subscriber driven on its caller's thread: run_for() polls the broker connection and hands
// every message to a callback. It reconnects with the jittered backoff of ClientOptions and
// subscribes again to every filter on each connection (clean session), so retained messages
// arrive again after a reconnect. Contract: the process ignores SIGPIPE; not thread-safe.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "common/expected.hpp"
#include "mqtt/client_options.hpp"
#include "mqtt/publisher.hpp"

namespace windlog::mqtt {

struct ReceivedMessage {
  std::string_view topic;
  std::string_view payload;
  bool retained = false;
};
using MessageFn = std::function<void(const ReceivedMessage&)>;

struct SubscriberStatus {
  bool connected = false;
  std::uint64_t messages = 0;
  std::uint64_t connects = 0;
  std::uint64_t connect_failures = 0;
  std::uint64_t auth_failures = 0;
  std::string last_error;
};

class Subscriber {
 public:
  // filters are subscribed in the order given, at options.qos. The will is ignored.
  static Expected<std::unique_ptr<Subscriber>, std::string> create(ClientOptions options,
                                                                   std::vector<std::string> filters,
                                                                   LogFn log);
  ~Subscriber();
  Subscriber(const Subscriber&) = delete;
  Subscriber& operator=(const Subscriber&) = delete;

  // Runs the connection for up to duration (less if stop() is called from on_message or a
  // signal handler), calling on_message for each message received.
  void run_for(std::chrono::milliseconds duration, const MessageFn& on_message);
  // Makes run_for() return at its next step; async-signal-safe.
  void stop();

  SubscriberStatus status() const;  // from the connection's own counters

  struct Impl;

 private:
  explicit Subscriber(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace windlog::mqtt
