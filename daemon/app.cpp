#include "daemon/app.hpp"

#include <csignal>
#include <nlohmann/json.hpp>
#include <optional>

#include "common/clock.hpp"
#include "daemon/log.hpp"
#include "daemon/notify.hpp"

namespace windlog::daemon {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr auto kStatusInterval = std::chrono::seconds(1);

// The store event of a device state change; none for reconnecting, which always follows the
// disconnect that was recorded with its reason.
std::optional<store::EventKind> event_kind(DeviceStatus s) {
  switch (s) {
    case DeviceStatus::kConnected:
      return store::EventKind::kConnect;
    case DeviceStatus::kSilent:
      return store::EventKind::kSilent;
    case DeviceStatus::kDisconnected:
      return store::EventKind::kDisconnect;
    case DeviceStatus::kReconnecting:
      return std::nullopt;
  }
  return store::EventKind::kDisconnect;
}

}  // namespace

App::App(boost::asio::io_context& io, Invocation invocation, std::string default_web_root,
         std::shared_ptr<const ReplayData> replay)
    : io_(io),
      invocation_(std::move(invocation)),
      default_web_root_(std::move(default_web_root)),
      replay_(std::move(replay)),
      config_(invocation_.config),
      signals_(io, SIGTERM, SIGINT, SIGHUP),
      flush_timer_(io),
      status_timer_(io),
      exit_timer_(io) {}

App::~App() = default;

Expected<void, std::string> App::start() {
  started_at_ = Clock::now();
  log::set_level(config_.log_level);

  auto opened = store::Store::open(config_.store.db_path, config_.store.open);
  if (!opened) return unexpected("store: " + opened.error().describe());
  store_.emplace(std::move(*opened));
  if (auto rec = store_->recover_open_sessions(unix_time_ms()); rec) {
    for (const auto& r : *rec) {
      log::notice("store", "recovered session {} left open ({} samples)", r.id, r.sample_count);
    }
  } else {
    log::warning("store", "session recovery: {}", rec.error().describe());
  }
  store::SessionInfo info;
  // A replayed session starts at its first sample, as an imported one does.
  info.started_ms = replay_ ? replay_->first_t_ms() : unix_time_ms();
  info.device_path = replay_ ? "replay:" + replay_->path : config_.device.port;
  session_started_ms_ = info.started_ms;
  info.site = config_.site.name;
  info.height_m = config_.site.height_m;
  info.roughness_m = config_.site.roughness_m;
  info.terrain = config_.site.terrain;
  info.notes = std::string("windlogd station ") + config_.site.station;
  auto session = store_->open_session(info);
  if (!session) return unexpected("store: " + session.error().describe());
  session_ = *session;
  store_api_ = std::make_unique<StoreApi>(config_.store.db_path);
  log::info("store", "recording session {} in {}", session_, config_.store.db_path);

  if (config_.mqtt.enabled()) {
    // A broker that is down is the publisher's business; only unusable options end up here,
    // and even then the station records without MQTT.
    auto bridge = MqttBridge::start(config_, {session_, info.started_ms});
    if (bridge) {
      mqtt_ = std::move(*bridge);
    } else {
      mqtt_error_ = bridge.error();
      log::error("mqtt", "not publishing: {}", mqtt_error_);
    }
  }

  model_ = default_model(config_);
  auto field = LiveField::create(config_.field, model_.u, model_.v);
  if (!field) return unexpected("live field: " + field.error());
  field_ = std::move(*field);

  const ListenOptions& listen = config_.listen;
  server_ = std::make_unique<server::Server>(io_, *field_, *this, config_.server, listen.web_root);
  if (auto s = server_->start(listen.address, listen.port); !s) {
    return unexpected("server: " + s.error());
  }
  log::notice("server", "listening on http://{}:{}/ (stream ws://{}:{}/v1/stream, web root {})",
              listen.address, server_->port(), listen.address, server_->port(), listen.web_root);

  refitter_ = std::make_unique<Refitter>(io_, static_cast<std::size_t>(config_.model.window),
                                         config_.fit, config_.refit.sequential);
  ingest_ = std::make_unique<Ingest>(
      io_, config_.device, [this](const lutron::Sample& s) { on_sample(s); },
      [this](DeviceStatus st, const std::string& port, const std::string& detail) {
        on_device(st, port, detail);
      });
  if (replay_) attach_replay();
  ingest_->start();

  wait_signals();
  schedule_flush();
  watchdog_ = notify::watchdog_interval();
  schedule_status();
  notify::ready();
  return {};
}

void App::on_sample(const lutron::Sample& s) {
  ++counters_.samples;
  last_sample_ms_ = s.t_ms;
  store::SampleRow row{s.t_ms, s.speed_ms, s.temp_c, s.unit_code, s.flags};
  if (auto r = store_->append(session_, row); !r) {
    ++counters_.samples_refused;
    log::warning("store", "sample at {} refused: {}", s.t_ms, r.error().describe());
  }
  ring_speed_.push_back(s.speed_ms);
  ring_t_ms_.push_back(s.t_ms);
  while (ring_speed_.size() > static_cast<std::size_t>(config_.model.window)) {
    ring_speed_.pop_front();
    ring_t_ms_.pop_front();
  }
  if (mqtt_) mqtt_->on_sample(s);
  if (field_) field_->on_sample(s.speed_ms);
  if (server_)
    server_->hub().publish_channel(server::Channel::kSamples,
                                   protocol::sample_json(s.t_ms, s.speed_ms));
  ++since_refit_;
  maybe_refit();
}

void App::maybe_refit() {
  if (stopping_ || ring_speed_.size() < static_cast<std::size_t>(config_.model.window) ||
      since_refit_ < static_cast<std::size_t>(config_.model.refit_every)) {
    return;
  }
  std::vector<double> window(ring_speed_.begin(), ring_speed_.end());
  // since_refit_: the samples since the last submitted window (the first window's all count).
  const bool queued =
      refitter_->submit(std::move(window), since_refit_, ring_t_ms_.front(), ring_t_ms_.back(),
                        [this](RefitOutcome o) { on_refit(std::move(o)); });
  if (!queued) {
    ++counters_.refits_skipped;  // still fitting the previous window; try at the next sample
    return;
  }
  since_refit_ = 0;
}

void App::on_refit(RefitOutcome o) {
  if (stopping_) return;
  ++counters_.refits;
  const int window = static_cast<int>(o.samples);
  if (!o.result) {
    const auto reason = std::string(wind::fit_error_code_name(o.result.error().code)) + ": " +
                        o.result.error().message;
    return refit_failed(counters_.fits_failed, reason, {{"window_end_ms", o.window_end_ms}}, window,
                        fmt::format("window ending {} failed ({}); keeping the current model",
                                    o.window_end_ms, reason));
  }
  const wind::FitResult& fit = *o.result;
  std::optional<std::int64_t> fit_id;
  auto inserted = store_->insert_fit(
      fit_row(fit, session_, o.window_start_ms, o.window_end_ms, unix_time_ms()));
  if (inserted) {
    fit_id = *inserted;
  } else {
    log::warning("store", "fit not stored: {}", inserted.error().describe());
  }
  auto to_mqtt = [&](bool live) {
    if (mqtt_) mqtt_->on_fit(fit, fit_id, o.window_start_ms, o.window_end_ms, live);
  };
  LiveModel candidate = model_from_fit(fit, config_, fit_id, o.window_end_ms, window);
  server_->hub().publish_channel(
      server::Channel::kFits,
      protocol::fit_event_json(fit_id, fit.converged, fit.cost, candidate.info));
  if (!fit.converged) {
    to_mqtt(false);
    return refit_failed(
        counters_.fits_failed, "did not converge", {{"fit_id", fit_id ? json(*fit_id) : json()}},
        window,
        fmt::format("window ending {} did not converge (cost {:.3g}); keeping the model",
                    o.window_end_ms, fit.cost));
  }
  if (auto swapped = field_->set_models(candidate.u, candidate.v, config_.model.crossfade_s, false);
      !swapped) {
    to_mqtt(false);
    return refit_failed(counters_.models_refused, swapped.error(), json::object(), window,
                        "fitted model refused by the field: " + swapped.error());
  }
  model_ = std::move(candidate);
  to_mqtt(true);
  last_fit_ = fit;
  last_fit_at_ = Clock::now();
  log::info("refit",
            "model swapped: U={:.2f} m/s sigma={:.2f} alpha={:.2f} gamma={:.2f} ({:.0f} ms)",
            fit.stats.mean_speed_ms, fit.stats.sigma_ms, fit.params.alpha, fit.params.gamma,
            o.elapsed_s * 1e3);
  record_event(store::EventKind::kModelSwap, {{"fit_id", fit_id ? json(*fit_id) : json()}});
  server_->hub().publish_event(protocol::model_event_json(model_.info, config_.model.crossfade_s));
}

void App::refit_failed(std::uint64_t& counter, const std::string& reason, json details,
                       int window_samples, const std::string& log_message) {
  ++counter;
  log::warning("refit", "{}", log_message);
  details["reason"] = reason;
  record_event(store::EventKind::kRefitFailed, details);
  server_->hub().publish_event(protocol::fit_failed_event_json(reason, window_samples));
}

void App::on_device(DeviceStatus status, const std::string& port, const std::string& detail) {
  const bool changed = status != device_status_;
  device_status_ = status;
  device_port_ = port;
  if (field_) field_->set_device_offline(status != DeviceStatus::kConnected);
  if (mqtt_) mqtt_->on_device(status);
  const auto level =
      status == DeviceStatus::kConnected ? log::Level::kNotice : log::Level::kWarning;
  log::write(level, "ingest",
             fmt::format("device {} {}: {}", port, device_status_name(status), detail));
  if (!changed && status != DeviceStatus::kConnected) return;  // retries repeat
  if (const auto kind = event_kind(status))
    record_event(*kind, {{"port", port}, {"detail", detail}});
  if (server_) {
    server_->hub().publish_event(
        protocol::device_event_json(device_status_name(status), port, detail));
  }
}

void App::record_event(store::EventKind kind, const json& details) {
  // One time for both, so that the published event and the stored row agree.
  const std::int64_t t_ms = unix_time_ms();
  if (mqtt_) mqtt_->on_event(t_ms, store::to_string(kind), details);
  if (!store_) return;
  store::EventRow e;
  e.session_id = session_;
  e.t_ms = t_ms;
  e.kind = kind;
  e.details_json = details.dump(-1, ' ', false, json::error_handler_t::replace);
  if (auto r = store_->record_event(e); !r) {
    ++counters_.events_failed;
    log::warning("store", "event {} not recorded: {}", store::to_string(kind),
                 r.error().describe());
  }
}

void App::schedule_flush() {
  flush_timer_.expires_after(std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(config_.store.flush_interval_s)));
  flush_timer_.async_wait([this](const boost::system::error_code& ec) {
    if (ec || stopping_) return;
    flush_store();
    schedule_flush();
  });
}

void App::flush_store() {
  auto r = store_->flush();
  if (r) {
    if (flush_failing_) log::notice("store", "flushes succeed again");
    if (!unrecorded_store_error_.empty()) {
      auto details = json::parse(unrecorded_store_error_);
      details["recorded_late"] = true;
      record_event(store::EventKind::kStoreError, details);
      unrecorded_store_error_.clear();
    }
    flush_failing_ = false;
    return;
  }
  // Samples stay buffered in the store; log the first failure of a streak, not every second.
  if (!flush_failing_) {
    log::error("store", "flush failed ({} samples buffered): {}", store_->pending_samples(),
               r.error().describe());
    const json details{{"code", std::string(store::to_string(r.error().code))},
                       {"pending", store_->pending_samples()},
                       {"failed_at_ms", unix_time_ms()}};
    const auto failed_before = counters_.events_failed;
    record_event(store::EventKind::kStoreError, details);
    // A full disk usually refuses the event too: keep it for the first successful flush.
    if (counters_.events_failed != failed_before) unrecorded_store_error_ = details.dump();
  }
  flush_failing_ = true;
}

void App::schedule_status() {
  auto interval = std::chrono::duration_cast<Clock::duration>(kStatusInterval);
  if (watchdog_) {
    interval = std::min(interval, std::chrono::duration_cast<Clock::duration>(*watchdog_ / 2));
  }
  status_timer_.expires_after(interval);
  status_timer_.async_wait([this](const boost::system::error_code& ec) {
    if (ec || stopping_) return;
    if (watchdog_) notify::watchdog();
    const std::string fit_age =
        last_fit_ ? fmt::format("{:.0f}s",
                                std::chrono::duration<double>(Clock::now() - last_fit_at_).count())
                  : std::string("none");
    notify::status(fmt::format("samples={} fit_age={} clients={} device={}", counters_.samples,
                               fit_age, server_->hub().client_count(),
                               device_status_name(device_status_)));
    schedule_status();
  });
}

}  // namespace windlog::daemon
