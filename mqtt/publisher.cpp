#include "mqtt/publisher.hpp"

#include <mosquitto.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "mqtt/link.hpp"
#include "mqtt/payload.hpp"

namespace windlog::mqtt {

namespace {

constexpr auto kPollStep = std::chrono::milliseconds(200);

struct Message {
  std::string topic, payload;
};

std::int64_t unix_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

struct Publisher::Impl {
  ClientOptions options;
  LogFn log;
  std::unique_ptr<Link> link;
  std::thread worker;

  // Shared with the callers, under mutex.
  mutable std::mutex mutex;
  std::deque<Message> queue;
  std::map<std::string, std::string> retained;  // topic -> latest payload
  std::set<std::string> dirty;                  // retained topics not yet sent as they are now
  PublisherStatus status;
  bool stopping = false;
  std::chrono::milliseconds drain{0};

  // The worker's own: mid -> the message in flight (nullopt: a retained one, which is sent
  // again from `retained` after a reconnect anyway).
  std::map<int, std::optional<Message>> inflight;
  // At QoS 0 libmosquitto may report a message written from inside mosquitto_publish(), before
  // its mid is known here: such reports are kept while sending, and matched when it returns.
  bool sending = false;
  std::set<int> reported_while_sending;
  bool announce_online = false;  // a new connection's first message, "online", is due

  Link::Hooks hooks() {
    return {[this] { connected(); },
            [this](bool was_connected) { lost(was_connected); },
            [this](int mid) { acknowledged(mid); },
            {}};
  }

  void connected() {
    std::lock_guard lock(mutex);
    status.connected = true;
    status.state = "connected";
    status.connected_since_ms = unix_ms();
    for (const auto& [topic, payload] : retained) dirty.insert(topic);
    // Sent by pump(), not here: libmosquitto calls this holding its own locks, and publishing
    // from inside would take them in another order than everywhere else.
    announce_online = options.will.has_value();
  }

  // Puts the unacknowledged messages back at the head of the queue, in their order.
  void lost(bool) {
    announce_online = false;
    std::lock_guard lock(mutex);
    for (auto it = inflight.rbegin(); it != inflight.rend(); ++it) {
      if (it->second) queue.push_front(std::move(*it->second));
    }
    inflight.clear();
    while (queue.size() > queue_limit()) {
      queue.pop_front();
      ++status.dropped;
    }
    status.queued = queue.size();
    status.inflight = 0;
    status.connected = false;
    status.connected_since_ms = 0;
    status.state = link->counters().auth_refused ? "auth_failed" : "retrying";
  }

  void acknowledged(int mid) {
    if (inflight.erase(mid) == 0) {
      if (sending) reported_while_sending.insert(mid);
      return;
    }
    std::lock_guard lock(mutex);
    ++status.published;
    status.inflight = inflight.size();
  }

  std::size_t queue_limit() const {
    return static_cast<std::size_t>(std::max(1, options.queue_messages));
  }

  // Hands one message to libmosquitto; false if the connection is unusable (the message is
  // then the caller's to keep).
  bool send(const std::string& topic, const std::string& payload, bool retain) {
    int mid = 0;
    sending = true;
    const int rc =
        mosquitto_publish(link->handle(), &mid, topic.c_str(), static_cast<int>(payload.size()),
                          payload.data(), options.qos, retain);
    sending = false;
    const bool done = reported_while_sending.erase(mid) > 0;
    reported_while_sending.clear();
    if (rc == MOSQ_ERR_SUCCESS && done) {
      std::lock_guard lock(mutex);
      ++status.published;
      return true;
    }
    if (rc == MOSQ_ERR_SUCCESS) {
      inflight[mid] = retain ? std::nullopt : std::optional<Message>(Message{topic, payload});
      return true;
    }
    if (rc == MOSQ_ERR_PAYLOAD_SIZE || rc == MOSQ_ERR_INVAL || rc == MOSQ_ERR_MALFORMED_UTF8) {
      if (log) log(LogLevel::kWarning, "message to " + topic + " refused: " + error_text(rc));
      std::lock_guard lock(mutex);
      ++status.dropped;
      return true;  // sending it again would fail again
    }
    link->fail("publish: " + error_text(rc));
    return false;
  }

  // Hands messages to the socket while the in-flight window has room: retained state first.
  void pump() {
    const auto window = static_cast<std::size_t>(std::max(1, options.max_inflight));
    // Online first, so that everything after it is seen as coming from a live station.
    if (announce_online && link->connected()) {
      if (!send(options.will->topic, kOnline, true)) return;
      announce_online = false;
    }
    while (link->connected() && inflight.size() < window) {
      std::string topic, payload;
      bool retain = false;
      {
        std::lock_guard lock(mutex);
        if (!dirty.empty()) {
          topic = *dirty.begin();
          dirty.erase(dirty.begin());
          payload = retained[topic];
          retain = true;
        } else if (!queue.empty()) {
          topic = std::move(queue.front().topic);
          payload = std::move(queue.front().payload);
          queue.pop_front();
          status.queued = queue.size();
        } else {
          return;
        }
      }
      if (!send(topic, payload, retain)) {
        std::lock_guard lock(mutex);
        if (retain) {
          dirty.insert(topic);
        } else {
          queue.push_front({std::move(topic), std::move(payload)});
          status.queued = queue.size();
        }
        return;
      }
      std::lock_guard lock(mutex);
      status.inflight = inflight.size();
    }
  }

  void step(Link::Clock::time_point deadline) {
    link->step(deadline);
    const LinkCounters& c = link->counters();
    std::lock_guard lock(mutex);
    status.connects = c.connects;
    status.connect_failures = c.connect_failures;
    status.auth_failures = c.auth_failures;
    status.disconnects = c.disconnects;
    status.last_error = c.last_error;
    if (!link->connected() && link->handle() && status.state != "auth_failed") {
      status.state = "connecting";
    }
  }

  bool stopping_now() {
    std::lock_guard lock(mutex);
    return stopping;
  }

  void run() {
    while (!stopping_now()) {
      pump();
      step(Link::Clock::now() + kPollStep);
    }
    finish();
  }

  // Stopping: drain within the deadline, then the will's payload and a clean DISCONNECT.
  void finish() {
    const auto deadline = Link::Clock::now() + drain;
    while (link->connected() && Link::Clock::now() < deadline) {
      pump();
      bool empty = false;
      {
        std::lock_guard lock(mutex);
        empty = queue.empty() && dirty.empty();
      }
      if (empty && inflight.empty()) break;
      step(deadline);
    }
    if (link->connected() && options.will) {
      send(options.will->topic, options.will->payload, options.will->retain);
      const auto until = Link::Clock::now() + std::chrono::milliseconds(300);
      while (link->connected() && !inflight.empty() && Link::Clock::now() < until) step(until);
    }
    link->close();
    std::lock_guard lock(mutex);
    status.connected = false;
    status.state = "stopped";
    status.inflight = 0;
  }
};

Expected<std::unique_ptr<Publisher>, std::string> Publisher::start(ClientOptions options,
                                                                   LogFn log) {
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  impl->log = log;
  auto link = Link::create(std::move(options), std::move(log), impl->hooks());
  if (!link) return unexpected(link.error());
  impl->link = std::move(*link);
  auto* raw = impl.get();
  raw->worker = std::thread([raw] { raw->run(); });
  return std::unique_ptr<Publisher>(new Publisher(std::move(impl)));
}

Publisher::Publisher(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Publisher::~Publisher() {
  stop();
}

void Publisher::publish(std::string topic, std::string payload) {
  {
    std::lock_guard lock(impl_->mutex);
    if (impl_->queue.size() >=
        static_cast<std::size_t>(std::max(1, impl_->options.queue_messages))) {
      impl_->queue.pop_front();
      ++impl_->status.dropped;
    }
    impl_->queue.push_back({std::move(topic), std::move(payload)});
    ++impl_->status.enqueued;
    impl_->status.queued = impl_->queue.size();
  }
  impl_->link->wake();
}

void Publisher::retain(std::string topic, std::string payload) {
  {
    std::lock_guard lock(impl_->mutex);
    impl_->dirty.insert(topic);
    impl_->retained[std::move(topic)] = std::move(payload);
  }
  impl_->link->wake();
}

PublisherStatus Publisher::status() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->status;
}

const ClientOptions& Publisher::options() const {
  return impl_->options;
}

void Publisher::stop(std::chrono::milliseconds drain) {
  {
    std::lock_guard lock(impl_->mutex);
    if (impl_->stopping) return;
    impl_->stopping = true;
    impl_->drain = drain;
  }
  impl_->link->wake();
  if (impl_->worker.joinable()) impl_->worker.join();
}

}  // namespace windlog::mqtt
