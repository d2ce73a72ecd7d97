#pragma once
// A publisher that never blocks its caller: publish() and retain() take a lock for a queue
// push and return. A worker thread of its own owns the broker connection (libmosquitto, driven
// by poll(2)), reconnects with jittered exponential backoff, and keeps the bounds:
//
// - Non-retained messages wait in a queue of queue_messages; when it is full the OLDEST is
//   dropped and counted. Messages in flight (handed to the socket, not yet acknowledged at
//   QoS 1 or written at QoS 0) are at most max_inflight; on a lost connection they go back to
//   the head of the queue and are sent again after reconnecting (at least once: a subscriber
//   may see a QoS 1 message twice).
// - Retained messages are state, not a stream: each topic keeps only its latest payload, which
//   is sent before any queued message and sent again after every reconnect. They are never
//   dropped, only superseded.
// - On every connection the will's topic (status) is sent "online" first; stop() sends the
//   will's payload itself before a clean DISCONNECT, since the broker sends a will only when a
//   connection is lost.
//
// Contract: the process ignores SIGPIPE (libmosquitto writes to its socket with write(2)).
// Log lines come on the worker thread and must be thread-safe. Every method is thread-safe.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "common/expected.hpp"
#include "mqtt/client_options.hpp"

namespace windlog::mqtt {

enum class LogLevel { kError, kWarning, kNotice, kInfo, kDebug };
using LogFn = std::function<void(LogLevel, const std::string&)>;

struct PublisherStatus {
  // connecting | connected | retrying (waiting out the backoff) | auth_failed (the broker
  // refused the credentials; retried at the backoff's ceiling) | stopped
  std::string state = "connecting";
  bool connected = false;
  std::size_t queued = 0;               // non-retained messages waiting
  std::size_t inflight = 0;             // handed to the socket, not yet acknowledged
  std::uint64_t enqueued = 0;           // publish() calls
  std::uint64_t published = 0;          // acknowledged (QoS 1) or written (QoS 0), retained too
  std::uint64_t dropped = 0;            // oldest queued messages dropped because the queue was full
  std::uint64_t connects = 0;           // successful connections
  std::uint64_t connect_failures = 0;   // attempts that failed, refused ones included
  std::uint64_t auth_failures = 0;      // refusals for bad credentials or authorisation
  std::uint64_t disconnects = 0;        // established connections lost
  std::string last_error;               // the latest failure, in words; "" if none yet
  std::int64_t connected_since_ms = 0;  // Unix ms of the current connection; 0 when none
};

class Publisher {
 public:
  // Starts the worker, which connects at once. Fails only if the handle cannot be made.
  static Expected<std::unique_ptr<Publisher>, std::string> start(ClientOptions options, LogFn log);
  ~Publisher();  // stop(1 s)
  Publisher(const Publisher&) = delete;
  Publisher& operator=(const Publisher&) = delete;

  // Queues one message at the options' QoS, not retained.
  void publish(std::string topic, std::string payload);
  // Sets the retained state of topic (published now, or once connected, and after reconnects).
  void retain(std::string topic, std::string payload);

  PublisherStatus status() const;
  const ClientOptions& options() const;

  // Sends what it can within drain (retained state first, then the queue), the will's payload
  // retained, then DISCONNECT; joins the worker. Idempotent.
  void stop(std::chrono::milliseconds drain = std::chrono::seconds(1));

  struct Impl;

 private:
  explicit Publisher(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace windlog::mqtt
