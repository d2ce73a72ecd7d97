#include "daemon/replay_source.hpp"

#include <boost/asio/post.hpp>
#include <nlohmann/json.hpp>

namespace windlog::daemon {
namespace {

constexpr std::int64_t kSecondMs = 1000;
// Items per turn of the loop at speed 0 (or when late): the server and timers run in between.
constexpr int kBatchItems = 256;
// How often a held replay looks again (a fit takes tens to hundreds of ms).
constexpr auto kHoldPoll = std::chrono::milliseconds(5);

}  // namespace

ReplaySource::ReplaySource(boost::asio::io_context& io, std::shared_ptr<const ReplayData> data,
                           double speed, ReplaySinks sinks)
    : io_(io),
      data_(std::move(data)),
      speed_(speed),
      sinks_(std::move(sinks)),
      timer_(io),
      alive_(std::make_shared<bool>(true)) {}

ReplaySource::~ReplaySource() {
  stop();
}

void ReplaySource::start() {
  if (started_) return;
  started_ = true;
  boost::asio::post(io_, [this, alive = alive_] {
    if (*alive) step();
  });
}

void ReplaySource::stop() {
  stopped_ = true;
  *alive_ = false;
  timer_.cancel();
}

void ReplaySource::wait_then(Clock::duration d, void (ReplaySource::*next)()) {
  timer_.expires_after(d);
  timer_.async_wait([this, alive = alive_, next](const boost::system::error_code& ec) {
    if (!ec && *alive) (this->*next)();
  });
}

void ReplaySource::step() {
  for (int n = 0; n < kBatchItems; ++n) {
    if (stopped_) return;
    if (!pending_ && !fetch()) {
      finish();
      return;
    }
    if (sinks_.hold && sinks_.hold()) {
      held_ = true;
      wait_then(kHoldPoll, &ReplaySource::step);
      return;
    }
    const auto now = Clock::now();
    if (held_) {
      // Pace on from the release, not from before the wait: no burst to catch up.
      held_ = false;
      anchor_wall_ = now;
      anchor_t_ms_ = items_ > 0 ? replay_t_ms_ : pending_->t_ms;
    }
    if (speed_ > 0) {
      if (!anchor_wall_) {
        anchor_wall_ = now;
        anchor_t_ms_ = pending_->t_ms;
      }
      const auto due =
          *anchor_wall_ +
          std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double, std::milli>(
              static_cast<double>(pending_->t_ms - anchor_t_ms_) / speed_));
      if (due > now) {
        wait_then(due - now, &ReplaySource::step);
        return;
      }
    }
    const Item item = std::move(*pending_);
    pending_.reset();
    deliver(item);
  }
  boost::asio::post(io_, [this, alive = alive_] {
    if (*alive) step();
  });
}

bool ReplaySource::fetch() {
  const ReplayData& d = *data_;
  if (d.format == ReplayFormat::kCsv) {
    if (position_ >= d.rows.size()) return false;
    const store::SampleRow& row = d.rows[position_++];
    lutron::Sample s;
    s.t_ms = row.t_ms;
    s.speed_ms = row.speed_ms;
    s.temp_c = row.temp_c;
    s.unit_code = row.unit_code;
    s.flags = row.flags;
    pending_ = Item{row.t_ms, std::nullopt, std::move(s)};
    return true;
  }
  // One byte at a time, so the replay can stop at the frame that completes a reading.
  while (!pending_ && position_ < d.bytes.size()) {
    parser_.feed(std::span(d.bytes.data() + position_, 1), [&](const lutron::Reading& r) {
      std::int64_t t_ms = d.start_ms;
      if (r.kind() == lutron::Quantity::kSpeed) {
        t_ms += kSecondMs * static_cast<std::int64_t>(speed_readings_++);
      } else if (speed_readings_ > 0) {
        t_ms += kSecondMs * static_cast<std::int64_t>(speed_readings_ - 1);
      }
      pending_ = Item{t_ms, r, std::nullopt};
    });
    ++position_;
  }
  return pending_.has_value();
}

void ReplaySource::deliver(const Item& item) {
  ++items_;
  replay_t_ms_ = item.t_ms;
  if (item.reading && sinks_.on_reading) sinks_.on_reading(*item.reading, item.t_ms);
  if (item.sample && sinks_.on_sample) sinks_.on_sample(*item.sample);
}

void ReplaySource::finish() {
  // An incomplete last candidate is counted as at the end of a serial stream.
  if (data_->format == ReplayFormat::kCapture) parser_.finish();
  if (sinks_.on_drained) sinks_.on_drained();
  if (!stopped_) end_when_released();
}

void ReplaySource::end_when_released() {
  if (stopped_) return;
  if (sinks_.hold && sinks_.hold()) {
    wait_then(kHoldPoll, &ReplaySource::end_when_released);
    return;
  }
  done_ = true;
  if (sinks_.on_end) sinks_.on_end();
}

nlohmann::json ReplaySource::status_json() const {
  const ReplayData& d = *data_;
  return {{"file", d.path},
          {"format", replay_format_name(d.format)},
          {"speed", speed_},
          {"position", position_},
          {"total", d.total()},
          {"items", items_},
          {"replay_t_ms", items_ > 0 ? nlohmann::json(replay_t_ms_) : nlohmann::json()},
          {"done", done_}};
}

}  // namespace windlog::daemon
