#pragma once
// One broker connection, driven by poll(2) on its owner's thread: the part the publisher and the
// subscriber share. step() connects when the backoff allows, polls the socket and a wake-up
// descriptor, runs libmosquitto's read, write and housekeeping, and tears the connection down
// on any failure (a refused CONNACK, a lost socket, no CONNACK within 10 s), scheduling the
// next attempt with the jittered backoff of ClientOptions. A refusal of the credentials is
// retried at the backoff's ceiling: new credentials need a restart anyway.
//
// Every callback runs on the owner's thread, inside step(). Only wake() may be called from
// another thread (or a signal handler).

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <string>

#include "mqtt/client_options.hpp"
#include "mqtt/connection.hpp"
#include "mqtt/publisher.hpp"

struct mosquitto;
struct mosquitto_message;

namespace windlog::mqtt {

struct LinkCounters {
  std::uint64_t connects = 0;          // CONNACK 0
  std::uint64_t connect_failures = 0;  // attempts that never became a connection
  std::uint64_t auth_failures = 0;     // CONNACK 4 or 5
  std::uint64_t disconnects = 0;       // established connections lost
  std::string last_error;
  bool auth_refused = false;  // the latest failure was a refusal of the credentials
};

class Link {
 public:
  using Clock = std::chrono::steady_clock;
  struct Hooks {
    std::function<void()> connected;               // after CONNACK 0
    std::function<void(bool was_connected)> lost;  // after a teardown
    std::function<void(int mid)> published;        // PUBACK, or a QoS 0 message written
    std::function<void(const mosquitto_message&)> message;
  };

  // Fails only if the wake-up descriptor or a first client handle cannot be made.
  static Expected<std::unique_ptr<Link>, std::string> create(ClientOptions options, LogFn log,
                                                             Hooks hooks);
  ~Link();
  Link(const Link&) = delete;
  Link& operator=(const Link&) = delete;

  // One round: connect if due, then poll for at most until deadline (and at most 200 ms).
  void step(Clock::time_point deadline);
  // The handle while a connection is up or being made; null otherwise. For publish/subscribe.
  mosquitto* handle() const { return mosq_; }
  bool connected() const { return connected_; }
  // Marks the connection unusable; the current step() tears it down with reason.
  void fail(std::string reason);
  // A clean DISCONNECT (if connected) and the handle freed; no further connection is made.
  void close();
  // Makes a step() in progress return; async-signal-safe.
  void wake();

  const LinkCounters& counters() const { return counters_; }
  const ClientOptions& options() const { return options_; }

 private:
  Link(ClientOptions options, LogFn log, Hooks hooks, int wake_fd);
  void connect();
  void teardown(std::string reason);  // by value: it is often drop_reason_, which it clears
  static void on_connect(mosquitto*, void* obj, int rc);
  static void on_disconnect(mosquitto*, void* obj, int rc);
  static void on_publish(mosquitto*, void* obj, int mid);
  static void on_message(mosquitto*, void* obj, const mosquitto_message* m);

  ClientOptions options_;
  LogFn log_;
  Hooks hooks_;
  LibraryUse lib_;
  int wake_fd_ = -1;
  mosquitto* mosq_ = nullptr;
  bool connected_ = false, drop_ = false, closed_ = false, auth_ = false;
  std::string drop_reason_;
  Clock::time_point attempt_started_{}, next_attempt_{};
  int failures_ = 0;
  LinkCounters counters_;
  std::mt19937_64 rng_{std::random_device{}()};
};

}  // namespace windlog::mqtt
