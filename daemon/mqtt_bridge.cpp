#include "daemon/mqtt_bridge.hpp"

#include <cmath>

#include "daemon/api.hpp"
#include "daemon/log.hpp"
#include "mqtt/discovery.hpp"
#include "mqtt/payload.hpp"
#include "protocol/server_message.hpp"

namespace windlog::daemon {
namespace {

using nlohmann::json;
using protocol::finite_or_null;
using Clock = std::chrono::steady_clock;

constexpr std::size_t kGustSamples = 3;

json with_sd(double value, double sd) {
  return {{"value", finite_or_null(value)}, {"sd", finite_or_null(sd)}};
}

log::Level level_of(mqtt::LogLevel l) {
  switch (l) {
    case mqtt::LogLevel::kError:
      return log::Level::kError;
    case mqtt::LogLevel::kWarning:
      return log::Level::kWarning;
    case mqtt::LogLevel::kNotice:
      return log::Level::kNotice;
    case mqtt::LogLevel::kInfo:
      return log::Level::kInfo;
    case mqtt::LogLevel::kDebug:
      return log::Level::kDebug;
  }
  return log::Level::kInfo;
}

}  // namespace

Expected<std::unique_ptr<MqttBridge>, std::string> MqttBridge::start(const Config& config,
                                                                     Run run) {
  auto publisher =
      mqtt::Publisher::start(config.mqtt.client, [](mqtt::LogLevel l, const std::string& text) {
        log::write(level_of(l), "mqtt", text);  // one write(2) per line: safe off the loop
      });
  if (!publisher) return unexpected(publisher.error());
  std::unique_ptr<MqttBridge> bridge(new MqttBridge(config, run, std::move(*publisher)));
  const MqttOptions& m = config.mqtt;
  mqtt::DiscoveryInput in{m.discovery_prefix, config.site.station, m.topic_prefix, config.site.name,
                          kVersion};
  // Without discovery the configs are cleared (an empty retained payload deletes a retained
  // message), so that sensors announced by an earlier run disappear from Home Assistant.
  for (auto& d : mqtt::discovery_messages(in)) {
    bridge->publisher_->retain(d.topic, m.discovery ? std::move(d.payload) : std::string());
  }
  bridge->publish_state();
  log::notice("mqtt", "publishing to {} under {}/ (qos {}, discovery {})", m.url, m.topic_prefix,
              m.client.qos, m.discovery ? "on" : "off");
  return bridge;
}

MqttBridge::MqttBridge(const Config& config, Run run, std::unique_ptr<mqtt::Publisher> publisher)
    : config_(config), run_(run), publisher_(std::move(publisher)) {}

void MqttBridge::publish_record(const char* level, const json& payload, bool retain) {
  std::string topic = config_.mqtt.topic_prefix + "/" + level;
  std::string text = payload.dump(-1, ' ', false, json::error_handler_t::replace);
  if (retain) {
    publisher_->retain(std::move(topic), std::move(text));
  } else {
    publisher_->publish(std::move(topic), std::move(text));
  }
}

void MqttBridge::on_sample(const lutron::Sample& s) {
  ++samples_;
  last_sample_ = s;
  last_3s_ms_.push_back(s.speed_ms);
  while (last_3s_ms_.size() > kGustSamples) last_3s_ms_.pop_front();
  mqtt::SamplePayload p;
  p.origin = {config_.site.station, run_.session_id};
  p.t_ms = s.t_ms;
  p.wind_speed_m_s = s.speed_ms;
  if (std::isfinite(s.temp_c)) p.temperature_c = s.temp_c;
  p.unit = s.unit_code;
  p.flags = s.flags;
  publish_record(mqtt::kSampleTopic, mqtt::to_json(p), false);
  publish_state();
}

void MqttBridge::on_fit(const wind::FitResult& fit, std::optional<std::int64_t> fit_id,
                        std::int64_t window_start_ms, std::int64_t window_end_ms, bool live) {
  if (live) {
    model_stats_ = fit.stats;
    model_fit_id_ = fit_id;
    model_at_ = Clock::now();
  }
  json j = mqtt::origin_json({config_.site.station, run_.session_id});
  const wind::OlesenParams& p = fit.params;
  const wind::OlesenParams& e = fit.std_error;
  j["fit_id"] = fit_id ? json(*fit_id) : json();
  j["t_ms"] = window_end_ms;
  j["window_start_ms"] = window_start_ms;
  j["window_end_ms"] = window_end_ms;
  j["samples"] = fit.stats.count;
  j["converged"] = fit.converged;
  j["live"] = live;
  j["params"] = {{"A", with_sd(p.A, e.A)},
                 {"B", with_sd(p.B, e.B)},
                 {"alpha", with_sd(p.alpha, e.alpha)},
                 {"beta", with_sd(p.beta, e.beta)},
                 {"gamma", with_sd(p.gamma, e.gamma)}};
  j["peak"] = {{"f_m", with_sd(fit.fm, fit.fm_se)}, {"G_m", with_sd(fit.Gm, fit.Gm_se)}};
  j["near_bound"] = fit.near_bound;
  j["U_m_s"] = finite_or_null(fit.stats.mean_speed_ms);
  j["sigma_u_m_s"] = finite_or_null(fit.stats.sigma_ms);
  j["u_star_m_s"] = finite_or_null(fit.stats.ustar_ms);
  j["I_u"] = finite_or_null(fit.stats.turbulence_intensity);
  j["logrms_dex"] = finite_or_null(fit.logrms_fit);
  publish_record(mqtt::kFitTopic, j, config_.mqtt.retain_state);
  if (live) publish_state();
}

void MqttBridge::on_event(std::int64_t t_ms, std::string_view kind, const json& details) {
  json j = mqtt::origin_json({config_.site.station, run_.session_id});
  j["t_ms"] = t_ms;
  j["kind"] = kind;
  j["details"] = details;
  publish_record(mqtt::kEventTopic, j, false);
}

void MqttBridge::on_device(DeviceStatus status) {
  if (status == device_) return;
  device_ = status;
  publish_state();
}

json MqttBridge::state_json() const {
  json j = mqtt::origin_json({config_.site.station, run_.session_id});
  j["session_started_ms"] = run_.started_ms;
  j["t_ms"] = last_sample_ ? json(last_sample_->t_ms) : json();
  j["wind_speed_m_s"] = last_sample_ ? json(last_sample_->speed_ms) : json();
  j["wind_gust_m_s"] = last_3s_ms_.empty()
                           ? json()
                           : json(*std::max_element(last_3s_ms_.begin(), last_3s_ms_.end()));
  j["temperature_C"] = last_sample_ ? finite_or_null(last_sample_->temp_c) : json();
  j["samples"] = samples_;
  j["device"] = device_status_name(device_);
  if (model_stats_) {
    const double age_s = std::chrono::duration<double>(Clock::now() - model_at_).count();
    j["mean_wind_speed_m_s"] = finite_or_null(model_stats_->mean_speed_ms);
    j["sigma_u_m_s"] = finite_or_null(model_stats_->sigma_ms);
    j["u_star_m_s"] = finite_or_null(model_stats_->ustar_ms);
    j["turbulence_intensity"] = finite_or_null(model_stats_->turbulence_intensity);
    j["turbulence_intensity_pct"] = finite_or_null(100 * model_stats_->turbulence_intensity);
    j["model_age_s"] = std::round(age_s);
    j["fit_id"] = model_fit_id_ ? json(*model_fit_id_) : json();
  } else {
    for (const char* k :
         {"mean_wind_speed_m_s", "sigma_u_m_s", "u_star_m_s", "turbulence_intensity",
          "turbulence_intensity_pct", "model_age_s", "fit_id"}) {
      j[k] = nullptr;
    }
  }
  j["model"] = model_stats_ ? "fit" : config_.model.default_model;
  const SiteOptions& site = config_.site;
  j["site"] = {{"station", site.station},
               {"name", site.name},
               {"height_m", site.height_m},
               {"roughness_m", site.roughness_m},
               {"terrain", site.terrain},
               {"alpha", site.alpha},
               {"direction_deg", site.direction_deg}};
  return j;
}

void MqttBridge::publish_state() {
  publish_record(mqtt::kStateTopic, state_json(), config_.mqtt.retain_state);
}

json MqttBridge::status_json() const {
  const mqtt::PublisherStatus s = publisher_->status();
  const MqttOptions& m = config_.mqtt;
  return {{"enabled", true},
          {"broker", m.url},
          {"topic_prefix", m.topic_prefix},
          {"client_id", m.client.client_id},
          {"state", s.state},
          {"connected", s.connected},
          {"queued", s.queued},
          {"queue_limit", m.client.queue_messages},
          {"inflight", s.inflight},
          {"inflight_limit", m.client.max_inflight},
          {"enqueued", s.enqueued},
          {"published", s.published},
          {"dropped", s.dropped},
          {"connects", s.connects},
          {"connect_failures", s.connect_failures},
          {"auth_failures", s.auth_failures},
          {"disconnects", s.disconnects},
          {"last_error", s.last_error},
          {"connected_since_ms", s.connected_since_ms ? json(s.connected_since_ms) : json()}};
}

void MqttBridge::stop() {
  publisher_->stop();
}

}  // namespace windlog::daemon
