#include "mqtt/link.hpp"

#include <mosquitto.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

namespace windlog::mqtt {
namespace {
constexpr auto kPollStep = std::chrono::milliseconds(200);
constexpr auto kConnackTimeout = std::chrono::seconds(10);
}  // namespace

Expected<std::unique_ptr<Link>, std::string> Link::create(ClientOptions options, LogFn log,
                                                          Hooks hooks) {
  // One handle now, so that unusable options fail here rather than on every retry.
  auto probe = new_client(options, nullptr);
  if (!probe) return unexpected(probe.error());
  mosquitto_destroy(*probe);
  const int fd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (fd < 0) return unexpected(std::string("eventfd: ") + std::strerror(errno));
  return std::unique_ptr<Link>(new Link(std::move(options), std::move(log), std::move(hooks), fd));
}

Link::Link(ClientOptions options, LogFn log, Hooks hooks, int wake_fd)
    : options_(std::move(options)),
      log_(std::move(log)),
      hooks_(std::move(hooks)),
      wake_fd_(wake_fd) {}

Link::~Link() {
  close();
  ::close(wake_fd_);
}

void Link::wake() {
  const std::uint64_t one = 1;
  [[maybe_unused]] auto n = ::write(wake_fd_, &one, sizeof one);
}

void Link::fail(std::string reason) {
  if (drop_) return;
  drop_ = true;
  drop_reason_ = std::move(reason);
}

void Link::on_connect(mosquitto*, void* obj, int rc) {
  auto* self = static_cast<Link*>(obj);
  if (rc != 0) {
    self->auth_ = is_auth_refusal(rc);
    return self->fail(to_string(self->options_.url) +
                      " refused the connection: " + connack_reason(rc));
  }
  self->connected_ = true;
  self->failures_ = 0;
  ++self->counters_.connects;
  if (self->log_) {
    self->log_(LogLevel::kNotice,
               "connected to " + to_string(self->options_.url) + " as " + self->options_.client_id);
  }
  if (self->hooks_.connected) self->hooks_.connected();
}

void Link::on_disconnect(mosquitto*, void* obj, int rc) {
  static_cast<Link*>(obj)->fail("disconnected: " + error_text(rc));
}

void Link::on_publish(mosquitto*, void* obj, int mid) {
  auto* self = static_cast<Link*>(obj);
  if (self->hooks_.published) self->hooks_.published(mid);
}

void Link::on_message(mosquitto*, void* obj, const mosquitto_message* m) {
  auto* self = static_cast<Link*>(obj);
  if (m && self->hooks_.message) self->hooks_.message(*m);
}

void Link::connect() {
  attempt_started_ = Clock::now();
  auto made = new_client(options_, this);
  if (!made) return teardown("client: " + made.error());
  mosq_ = *made;
  mosquitto_connect_callback_set(mosq_, &Link::on_connect);
  mosquitto_disconnect_callback_set(mosq_, &Link::on_disconnect);
  mosquitto_publish_callback_set(mosq_, &Link::on_publish);
  mosquitto_message_callback_set(mosq_, &Link::on_message);
  const int rc = mosquitto_connect_async(mosq_, options_.url.host.c_str(), options_.url.port,
                                         options_.keepalive_s);
  if (rc != MOSQ_ERR_SUCCESS) {
    teardown("connect to " + to_string(options_.url) + ": " + error_text(rc));
  }
}

void Link::teardown(std::string reason) {
  const bool was_connected = connected_;
  if (mosq_) mosquitto_destroy(mosq_);
  mosq_ = nullptr;
  connected_ = drop_ = false;
  drop_reason_.clear();
  const bool auth = auth_;
  auth_ = false;
  if (auth) {
    ++counters_.auth_failures;
    failures_ = std::max(failures_, 30);
  }
  ++(was_connected ? counters_.disconnects : counters_.connect_failures);
  const bool first_of_streak = was_connected || reason != counters_.last_error;
  counters_.last_error = std::move(reason);
  counters_.auth_refused = auth;
  const double wait_s = backoff_s(options_, failures_++, std::uniform_real_distribution<>()(rng_));
  next_attempt_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                     std::chrono::duration<double>(wait_s));
  if (log_) {
    char retry[48];
    std::snprintf(retry, sizeof retry, "; retrying in %.1f s", wait_s);
    log_(!first_of_streak ? LogLevel::kDebug
         : auth           ? LogLevel::kError
                          : LogLevel::kWarning,
         counters_.last_error + retry);
  }
  if (hooks_.lost) hooks_.lost(was_connected);
}

void Link::step(Clock::time_point deadline) {
  if (!mosq_ && !closed_ && Clock::now() >= next_attempt_) connect();
  if (!mosq_) deadline = std::min(deadline, closed_ ? deadline : next_attempt_);
  pollfd fds[2] = {{wake_fd_, POLLIN, 0}, {-1, 0, 0}};
  nfds_t n = 1;
  if (mosq_ && mosquitto_socket(mosq_) >= 0) {
    fds[1] = {mosquitto_socket(mosq_),
              static_cast<short>(POLLIN | (mosquitto_want_write(mosq_) ? POLLOUT : 0)), 0};
    n = 2;
  }
  const auto left =
      std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
  const int timeout_ms = static_cast<int>(std::clamp<std::int64_t>(left, 0, kPollStep.count()));
  if (::poll(fds, n, timeout_ms) < 0 && errno != EINTR) return;
  if (fds[0].revents & POLLIN) {
    std::uint64_t count = 0;
    [[maybe_unused]] auto r = ::read(wake_fd_, &count, sizeof count);
  }
  if (!mosq_) return;
  int rc = MOSQ_ERR_SUCCESS;
  if (n == 2 && (fds[1].revents & (POLLIN | POLLERR | POLLHUP)))
    rc = mosquitto_loop_read(mosq_, 64);
  if (rc == MOSQ_ERR_SUCCESS && !drop_ && mosquitto_want_write(mosq_)) {
    rc = mosquitto_loop_write(mosq_, 16);
  }
  if (rc == MOSQ_ERR_SUCCESS && !drop_) rc = mosquitto_loop_misc(mosq_);
  if (rc != MOSQ_ERR_SUCCESS) {
    fail(std::string(connected_ ? "connection to " : "connecting to ") + to_string(options_.url) +
         " lost: " + error_text(rc));
  }
  if (!connected_ && Clock::now() - attempt_started_ > kConnackTimeout) {
    fail("no answer from " + to_string(options_.url) + " within 10 s");
  }
  if (drop_) teardown(drop_reason_);
}

void Link::close() {
  closed_ = true;
  if (!mosq_) return;
  if (connected_) {
    mosquitto_disconnect(mosq_);
    mosquitto_loop_write(mosq_, 1);
  }
  mosquitto_destroy(mosq_);
  mosq_ = nullptr;
  connected_ = false;
}

}  // namespace windlog::mqtt
