#include "daemon/ingest.hpp"

#include <chrono>
#include <nlohmann/json.hpp>

#include "common/clock.hpp"
#include "daemon/log.hpp"
#include "drivers/discovery/ports.hpp"

namespace windlog::daemon {

namespace {
constexpr auto kPollInterval = std::chrono::milliseconds(200);
constexpr auto kResolveRetry = std::chrono::seconds(5);

lutron::ReducerOptions reducer_options(const IngestOptions& o) {
  lutron::ReducerOptions r;
  r.clock = o.clock;
  return r;
}
}  // namespace

Ingest::Ingest(boost::asio::io_context& io, IngestOptions options, SampleSink on_sample,
               StatusSink on_status)
    : io_(io),
      options_(std::move(options)),
      on_sample_(std::move(on_sample)),
      on_status_(std::move(on_status)),
      reducer_(reducer_options(options_)),
      poll_timer_(io),
      retry_timer_(io) {}

Ingest::~Ingest() {
  // No sinks during destruction: the owner may be half gone.
  running_ = false;
  poll_timer_.cancel();
  retry_timer_.cancel();
  if (transport_) transport_->stop();
  if (replay_) replay_->stop();
}

void Ingest::use_replay(std::shared_ptr<const ReplayData> data, std::function<bool()> hold,
                        std::function<void()> on_end) {
  replay_data_ = std::move(data);
  replay_hold_ = std::move(hold);
  replay_end_ = std::move(on_end);
  // A capture has no time stamps: the k-th speed reading is the k-th second of the replay clock.
  lutron::ReducerOptions r = reducer_options(options_);
  r.clock = lutron::SampleClock::kFrames;
  reducer_ = lutron::Reducer(r);
}

void Ingest::start() {
  running_ = true;
  if (replay_data_) {
    // No poll: the replay completes its seconds itself, on its own clock.
    open_replay();
    return;
  }
  open_transport();
  schedule_poll();
}

void Ingest::stop() {
  if (!running_) return;
  running_ = false;
  poll_timer_.cancel();
  retry_timer_.cancel();
  if (transport_) transport_->stop();
  transport_.reset();
  if (replay_) replay_->stop();
  emit(reducer_.flush(unix_time_ms()));
}

void Ingest::reopen(IngestOptions options) {
  if (replay_data_) {
    log::notice("ingest", "reload: the replay of {} goes on (a replay is not reopened)",
                replay_data_->path);
    return;
  }
  stop();
  const bool clock_changed = options.clock != options_.clock;
  options_ = std::move(options);
  // Keep the reducer (and the frames clock's t0) across a reopen, so t_ms stays increasing in
  // the open session; a changed clock starts afresh.
  if (clock_changed) reducer_ = lutron::Reducer(reducer_options(options_));
  start();
}

void Ingest::open_transport() {
  if (!running_) return;
  auto path =
      discovery::resolve_port(options_.port, std::span(discovery::default_meter_adapters()));
  if (!path) {
    ++counters_.port_resolve_failures;
    log::warning("ingest", "no meter port ({}); retrying in {} s", path.error().message,
                 kResolveRetry.count());
    on_status_(DeviceStatus::kDisconnected, options_.port, path.error().message);
    retry_timer_.expires_after(kResolveRetry);
    retry_timer_.async_wait([this](const boost::system::error_code& ec) {
      if (!ec) open_transport();
    });
    return;
  }
  port_path_ = *path;
  serial::TransportOptions t;
  t.path = port_path_;
  t.silence_timeout =
      std::chrono::milliseconds(static_cast<std::int64_t>(options_.silence_s * 1000));
  transport_ = std::make_unique<serial::SerialTransport>(
      io_, t,
      [this](const serial::TimedReading& r, const lutron::FrameCounters&) { on_reading(r); },
      [this](const serial::StatusEvent& e) { on_status(e); });
  log::info("ingest", "reading {} ({} clock)", port_path_,
            lutron::sample_clock_name(options_.clock));
  transport_->start();
}

void Ingest::open_replay() {
  port_path_ = "replay:" + replay_data_->path;
  ReplaySinks sinks;
  sinks.on_reading = [this](const lutron::Reading& r, std::int64_t t_ms) {
    if (running_) emit(reducer_.add(r, t_ms));
  };
  sinks.on_sample = [this](const lutron::Sample& s) {
    if (running_) emit(s);
  };
  sinks.hold = replay_hold_;
  sinks.on_drained = [this] {
    if (running_) emit(reducer_.flush(0));  // the frames clock closes at its own time
  };
  sinks.on_end = [this] {
    if (!running_) return;
    on_status_(DeviceStatus::kDisconnected, port_path_,
               fmt::format("replay finished: {} samples", counters_.samples));
    if (replay_end_) replay_end_();
  };
  replay_ =
      std::make_unique<ReplaySource>(io_, replay_data_, options_.replay.speed, std::move(sinks));
  const double speed = options_.replay.speed;
  log::info("ingest", "replaying {}", describe_replay(*replay_data_));
  on_status_(
      DeviceStatus::kConnected, port_path_,
      fmt::format("replaying {} {} at {}", replay_format_name(replay_data_->format),
                  replay_data_->path, speed > 0 ? fmt::format("speed {:g}", speed) : "full speed"));
  replay_->start();
}

void Ingest::on_reading(const serial::TimedReading& r) {
  if (!running_) return;
  emit(reducer_.add(r.reading, r.t_ms));
}

void Ingest::on_status(const serial::StatusEvent& e) {
  if (!running_) return;
  DeviceStatus status = DeviceStatus::kConnected;
  switch (e.kind) {
    case serial::StatusKind::kConnected:
      status = DeviceStatus::kConnected;
      break;
    case serial::StatusKind::kReconnecting:
      status = DeviceStatus::kReconnecting;
      break;
    case serial::StatusKind::kSilent:
      status = DeviceStatus::kSilent;
      break;
    case serial::StatusKind::kDisconnected:
      status = DeviceStatus::kDisconnected;
      // The open second is complete as far as this connection goes.
      emit(reducer_.flush(unix_time_ms()));
      break;
  }
  on_status_(status, port_path_, e.detail);
}

void Ingest::schedule_poll() {
  poll_timer_.expires_after(kPollInterval);
  poll_timer_.async_wait([this](const boost::system::error_code& ec) {
    if (ec || !running_) return;
    emit(reducer_.poll(unix_time_ms()));
    schedule_poll();
  });
}

void Ingest::emit(const std::optional<lutron::Sample>& s) {
  if (!s) return;
  ++counters_.samples;
  on_sample_(*s);
}

nlohmann::json Ingest::counters_json() const {
  nlohmann::json j;
  j["samples"] = counters_.samples;
  j["port_resolve_failures"] = counters_.port_resolve_failures;
  if (replay_) {
    const bool capture = replay_data_->format == ReplayFormat::kCapture;
    j["connects"] = 1;
    j["disconnects"] = replay_->done() ? 1 : 0;
    j["open_failures"] = 0;
    j["bytes_read"] = capture ? replay_->position() : 0;
    j["frames"] = nlohmann::json::parse(lutron::counters_json(replay_->frame_counters()));
  } else if (transport_) {
    const auto t = transport_->counters();
    j["connects"] = t.connects;
    j["disconnects"] = t.disconnects;
    j["open_failures"] = t.open_failures;
    j["bytes_read"] = t.bytes_read;
    j["frames"] = nlohmann::json::parse(lutron::counters_json(transport_->frame_counters()));
  }
  const auto& rc = reducer_.counters();
  j["speed_readings"] = rc.speed_readings;
  j["temperature_readings"] = rc.temperature_readings;
  j["late_dropped"] = rc.late_dropped;
  return j;
}

nlohmann::json Ingest::replay_json() const {
  return replay_ ? replay_->status_json() : nlohmann::json();
}

}  // namespace windlog::daemon
