// App's lifecycle after start(): SIGHUP reloads what can change live (the device, the log level,
// the store's quota), SIGTERM and SIGINT shut down in the order that loses nothing (ingest, store
// flush and session close, then MQTT's "offline"), and the loop ends once every WebSocket
// connection has closed or a grace period has passed.
#include <algorithm>
#include <csignal>

#include "common/clock.hpp"
#include "daemon/app.hpp"
#include "daemon/log.hpp"
#include "daemon/notify.hpp"

namespace windlog::daemon {

namespace {

using Clock = std::chrono::steady_clock;

constexpr auto kExitGrace = std::chrono::seconds(3);
constexpr auto kExitPoll = std::chrono::milliseconds(20);

}  // namespace

void App::wait_signals() {
  signals_.async_wait([this](const boost::system::error_code& ec, int signo) {
    if (ec) return;
    if (signo == SIGHUP) {
      reload();
      wait_signals();
      return;
    }
    log::notice("daemon", "signal {}: shutting down", signo);
    shutdown();
  });
}

void App::reload() {
  notify::reloading();
  auto fresh = reload_config(invocation_, default_web_root_);
  if (!fresh) {
    log::error("daemon", "reload: {} (keeping the running configuration)", fresh.error().message);
    notify::ready();
    return;
  }
  const Config& c = *fresh;
  log::set_level(c.log_level);
  // Only the device and the log level change live; the rest is fixed by the open session, the
  // bound socket and the running field, and needs a restart (docs/operations.md).
  if (c.listen.address != config_.listen.address || c.listen.port != config_.listen.port ||
      c.store.db_path != config_.store.db_path || c.site.height_m != config_.site.height_m ||
      c.server.token != config_.server.token || c.mqtt.url != config_.mqtt.url ||
      c.mqtt.topic_prefix != config_.mqtt.topic_prefix) {
    log::warning("daemon", "reload: server, store, site, token and mqtt changes need a restart");
  }
  config_.device = c.device;
  config_.log_level = c.log_level;
  const std::int64_t max_pages = c.store.open.max_page_count;
  if (max_pages != config_.store.open.max_page_count) {
    // A quota raised (or lifted) on reload lets a store that hit it commit its backlog.
    if (auto cap = store_->set_max_page_count(max_pages); cap) {
      config_.store.open.max_page_count = max_pages;
      log::notice("daemon", "reload: store.max_page_count = {} (in force: {})", max_pages, *cap);
    } else {
      log::error("daemon", "reload: store.max_page_count: {}", cap.error().describe());
    }
  }
  if (!replay_) log::notice("daemon", "reload: reopening the device ({})", config_.device.port);
  ingest_->reopen(config_.device);
  notify::ready();
}

void App::shutdown() {
  if (stopping_) return;
  notify::stopping();
  // Ingest first: its last open second becomes a sample that is still stored.
  if (ingest_) ingest_->stop();
  stopping_ = true;
  if (server_) server_->stop();
  flush_timer_.cancel();
  status_timer_.cancel();
  boost::system::error_code ignored;
  signals_.cancel(ignored);
  if (store_) {
    if (auto r = store_->flush(); !r) log::error("store", "final flush: {}", r.error().describe());
    // A replayed session ends at its last sample (its clock is not the wall clock).
    const std::int64_t end_ms = replay_ ? std::max(session_started_ms_, last_sample_ms_)
                                        : std::max(unix_time_ms(), last_sample_ms_);
    if (auto r = store_->close_session(session_, end_ms); !r) {
      log::error("store", "closing session {}: {}", session_, r.error().describe());
    } else {
      log::notice("store", "session {} closed ({} samples)", session_, counters_.samples);
    }
  }
  refitter_.reset();
  if (mqtt_) mqtt_->stop();  // after the store: at most ~1 s more to say "offline"
  exit_deadline_ = Clock::now() + kExitGrace;
  wait_for_sessions();
}

void App::wait_for_sessions() {
  // Leave the loop once every connection has finished its close handshake, or at the deadline
  // if a peer does not answer.
  if (server_->context().open_connections == 0 || Clock::now() >= exit_deadline_) {
    io_.stop();
    return;
  }
  exit_timer_.expires_after(kExitPoll);
  exit_timer_.async_wait([this](const boost::system::error_code& ec) {
    if (!ec) wait_for_sessions();
  });
}

}  // namespace windlog::daemon
