#include "drivers/lutron/reducer.hpp"

#include <cmath>

namespace windlog::lutron {
namespace {

std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  std::int64_t q = a / b;
  if ((a % b != 0) && ((a < 0) != (b < 0))) --q;
  return q;
}

constexpr std::int64_t kSecondMs = 1000;

}  // namespace

std::string_view sample_clock_name(SampleClock c) {
  return c == SampleClock::kHost ? "host" : "frames";
}

std::optional<SampleClock> parse_sample_clock(std::string_view s) {
  if (s == "host") return SampleClock::kHost;
  if (s == "frames") return SampleClock::kFrames;
  return std::nullopt;
}

Reducer::Reducer(ReducerOptions options) : options_(options) {}

void Reducer::reset() {
  open_.reset();
  last_emitted_key_.reset();
  temp_c_ = std::numeric_limits<double>::quiet_NaN();
  temp_eff_ms_.reset();
  t0_ms_.reset();
  next_k_ = 0;
  pending_flow_ = false;
}

// The time "now" in the clock's own base: host time, or in frames mode the nominal time of the
// latest speed reading (temperatures belong to the nominal second they arrive in).
std::int64_t Reducer::effective_now(std::int64_t host_t_ms) const {
  if (options_.clock == SampleClock::kHost) return host_t_ms;
  if (open_) return open_->t_ms;
  if (t0_ms_) return *t0_ms_ + (next_k_ - 1) * kSecondMs;
  return host_t_ms;
}

std::optional<Sample> Reducer::close(std::int64_t eff_now_ms) {
  if (!open_) return std::nullopt;
  Sample s;
  s.t_ms = open_->t_ms;
  s.speed_ms = open_->sum_ms / open_->n;
  s.unit_code = open_->unit_code;
  s.flags = open_->flags;
  if (open_->n > 1) s.flags |= sample_flags::kReduced;
  if (temp_eff_ms_ && eff_now_ms - *temp_eff_ms_ <= options_.max_temp_age_ms) {
    s.temp_c = temp_c_;
  } else {
    s.flags |= sample_flags::kTempMissing;
  }
  last_emitted_key_ = open_->key;
  open_.reset();
  ++counters_.samples;
  return s;
}

std::optional<Sample> Reducer::add_speed(const Reading& r, std::int64_t host_t_ms) {
  ++counters_.speed_readings;
  std::optional<Sample> out;
  std::int64_t key = 0;
  std::int64_t t_ms = 0;
  if (options_.clock == SampleClock::kFrames) {
    if (!t0_ms_) t0_ms_ = host_t_ms;
    key = next_k_++;
    t_ms = *t0_ms_ + key * kSecondMs;
    out = close(t_ms);
  } else {
    key = floor_div(host_t_ms, kSecondMs);
    t_ms = key * kSecondMs;
    const std::int64_t newest = open_ ? open_->key : last_emitted_key_.value_or(key - 1);
    if (key < newest && (newest - key) * kSecondMs > kClockStepBackMs) {
      // The host clock stepped back: start over from the new time rather than drop everything.
      out = close(host_t_ms);
      last_emitted_key_.reset();
      temp_eff_ms_.reset();
    } else if (open_ && key <= open_->key) {
      key = open_->key;  // same second (or a few ms of jitter backwards): merge
    } else if (!open_ && last_emitted_key_ && key <= *last_emitted_key_) {
      ++counters_.late_dropped;
      return std::nullopt;
    } else if (open_) {
      out = close(host_t_ms);
    }
  }
  if (!open_) {
    open_ = OpenSecond{key, t_ms, 0.0, 0, r.unit_code, 0, host_t_ms};
    if (pending_flow_) open_->flags |= sample_flags::kFlowIgnored;
    pending_flow_ = false;
  }
  if (open_->n > 0 && open_->unit_code != r.unit_code) open_->flags |= sample_flags::kUnitMixed;
  open_->sum_ms += r.si;
  ++open_->n;
  open_->unit_code = r.unit_code;
  open_->last_host_ms = host_t_ms;
  return out;
}

std::optional<Sample> Reducer::add(const Reading& r, std::int64_t host_t_ms) {
  switch (r.kind()) {
    case Quantity::kSpeed:
      return add_speed(r, host_t_ms);
    case Quantity::kTemperature: {
      ++counters_.temperature_readings;
      temp_c_ = r.si;
      temp_eff_ms_ = effective_now(host_t_ms);
      if (open_) open_->last_host_ms = host_t_ms;
      if (options_.clock == SampleClock::kHost && open_ &&
          floor_div(host_t_ms, kSecondMs) > open_->key) {
        return close(host_t_ms);
      }
      return std::nullopt;
    }
    case Quantity::kFlow:
      ++counters_.flow_readings;
      if (open_) {
        open_->flags |= sample_flags::kFlowIgnored;
      } else {
        pending_flow_ = true;
      }
      return std::nullopt;
  }
  return std::nullopt;
}

std::optional<Sample> Reducer::poll(std::int64_t now_ms) {
  if (!open_) return std::nullopt;
  if (options_.clock == SampleClock::kHost) {
    if (now_ms >= open_->t_ms + kSecondMs + options_.host_grace_ms) return close(now_ms);
    return std::nullopt;
  }
  if (now_ms - open_->last_host_ms >= options_.frames_idle_flush_ms) {
    return close(open_->t_ms + kSecondMs);
  }
  return std::nullopt;
}

std::optional<Sample> Reducer::flush(std::int64_t now_ms) {
  if (!open_) return std::nullopt;
  return close(options_.clock == SampleClock::kHost ? now_ms : open_->t_ms + kSecondMs);
}

}  // namespace windlog::lutron
