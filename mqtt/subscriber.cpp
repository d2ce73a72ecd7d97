#include "mqtt/subscriber.hpp"

#include <mosquitto.h>

#include <algorithm>
#include <atomic>

#include "mqtt/link.hpp"

namespace windlog::mqtt {

struct Subscriber::Impl {
  std::vector<std::string> filters;
  std::unique_ptr<Link> link;
  std::atomic<bool> stopping{false};
  std::uint64_t messages = 0;
  const MessageFn* on_message = nullptr;
  bool subscribe_due = false;

  Link::Hooks hooks() {
    return {[this] { connected(); },
            [this](bool) { subscribe_due = false; },
            {},
            [this](const mosquitto_message& m) { received(m); }};
  }

  // The subscriptions are made again on every connection, by subscribe() after the step:
  // libmosquitto calls this holding its own locks, and subscribing from inside would take them
  // in another order than everywhere else.
  void connected() { subscribe_due = true; }

  void subscribe() {
    subscribe_due = false;
    for (const auto& f : filters) {
      const int rc = mosquitto_subscribe(link->handle(), nullptr, f.c_str(), link->options().qos);
      if (rc != MOSQ_ERR_SUCCESS) return link->fail("subscribe " + f + ": " + error_text(rc));
    }
  }

  void received(const mosquitto_message& m) {
    ++messages;
    if (!on_message || !*on_message) return;
    const std::string_view payload(static_cast<const char*>(m.payload),
                                   static_cast<std::size_t>(std::max(0, m.payloadlen)));
    (*on_message)({m.topic ? std::string_view(m.topic) : std::string_view(), payload, m.retain});
  }
};

Expected<std::unique_ptr<Subscriber>, std::string> Subscriber::create(
    ClientOptions options, std::vector<std::string> filters, LogFn log) {
  auto impl = std::make_unique<Impl>();
  impl->filters = std::move(filters);
  options.will.reset();
  auto link = Link::create(std::move(options), std::move(log), impl->hooks());
  if (!link) return unexpected(link.error());
  impl->link = std::move(*link);
  return std::unique_ptr<Subscriber>(new Subscriber(std::move(impl)));
}

Subscriber::Subscriber(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Subscriber::~Subscriber() = default;

void Subscriber::run_for(std::chrono::milliseconds duration, const MessageFn& on_message) {
  Impl& s = *impl_;
  s.on_message = &on_message;
  const auto deadline = Link::Clock::now() + duration;
  while (!s.stopping.load() && Link::Clock::now() < deadline) {
    s.link->step(deadline);
    if (s.subscribe_due && s.link->connected()) s.subscribe();
  }
  s.on_message = nullptr;
}

void Subscriber::stop() {
  impl_->stopping.store(true);
  impl_->link->wake();
}

SubscriberStatus Subscriber::status() const {
  const LinkCounters& c = impl_->link->counters();
  return {impl_->link->connected(), impl_->messages, c.connects,
          c.connect_failures,       c.auth_failures, c.last_error};
}

}  // namespace windlog::mqtt
