// App's side of the server (server::ServerHooks): the hello and the JSON API, answered from a
// StationSnapshot of the live state by daemon/api.cpp.
#include "daemon/app.hpp"

namespace windlog::daemon {

namespace {
using Clock = std::chrono::steady_clock;
}  // namespace

StationSnapshot App::snapshot() const {
  StationSnapshot s;
  s.config = &config_;
  s.model = model_.info;
  if (last_fit_) {
    s.last_fit = &*last_fit_;
    s.fit_age_s = std::chrono::duration<double>(Clock::now() - last_fit_at_).count();
  }
  s.uptime_s = std::chrono::duration<double>(Clock::now() - started_at_).count();
  s.session_id = session_;
  s.last_sample_ms = last_sample_ms_;
  s.device_status = device_status_;
  s.device_port = device_port_.empty() ? config_.device.port : device_port_;
  s.counters = counters_;
  if (server_) {
    const auto& hub = server_->hub();
    s.clients = hub.client_count();
    s.subscriptions = hub.group_count();
    s.subscribers = hub.subscriber_count();
    s.hub = hub.counters();
    s.server = server_->context().counters;
    s.connections = server_->context().open_connections;
  }
  if (field_) {
    s.low_band_ms = field_->low_band_ms();
    s.lowband_delay_s = field_->lowband_delay_s();
  }
  if (ingest_) {
    s.ingest = ingest_->counters_json();
    s.replay = ingest_->replay_json();
  }
  if (mqtt_) {
    s.mqtt = mqtt_->status_json();
  } else if (config_.mqtt.enabled()) {
    s.mqtt = {{"enabled", true}, {"state", "failed"}, {"last_error", mqtt_error_}};
  }
  if (store_) {
    s.store = store_->counters();
    s.store_pending = store_->pending_samples();
  }
  return s;
}

std::string App::hello_json() {
  return daemon::hello_json(snapshot());
}

server::HttpResponse App::api_get(std::string_view path,
                                  const std::map<std::string, std::string>& query) {
  return daemon::api_get(snapshot(), *store_api_, path, query);
}

}  // namespace windlog::daemon
