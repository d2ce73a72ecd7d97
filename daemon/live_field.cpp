#include "daemon/live_field.hpp"

#include <algorithm>
#include <cmath>

#include "common/clock.hpp"
#include "daemon/log.hpp"
#include "protocol/field_frame.hpp"
#include "wind/profile.hpp"

namespace windlog::daemon {

namespace {
constexpr std::size_t kMaxStepsPerAdvance = 1 << 16;
constexpr double kIntervalSmoothing = 0.2;  // EMA weight of the newest inter-sample time
constexpr double kMinRampS = 0.01, kMaxRampS = 2.0;
constexpr double kFillMarginS = 2.0;  // history generated beyond a new grid's reach
// The high band's outputs per transform: its filter spans 16 384 taps at 60 Hz, but the output
// buffer is only points x hop floats per component (512 KiB at 64 points), instead of
// points x 16 384 with the default hop; the transforms (18 432 points, every 34 s) cost
// well under 1 % of a core. A coherent stream has about twice as many series as points (the
// embedding's torus, wind/coherence.hpp), so it takes half the hop: the same buffer size, for
// twice the transforms (still about 1 % of a core).
constexpr std::size_t kHighBandHopSamples = 2048;
constexpr std::size_t kCoherentHighBandHopSamples = 1024;

}  // namespace

Expected<std::unique_ptr<LiveField>, std::string> LiveField::create(const LiveFieldOptions& opt,
                                                                    const wind::SpectrumModel& u,
                                                                    const wind::SpectrumModel& v) {
  const double dt_s = 1.0 / opt.rate_hz;
  wind::StreamGenerator::Config gc;
  gc.points = opt.points;
  gc.dt_s = dt_s;
  gc.block_samples = wind::StreamGenerator::recommended_block_samples(dt_s, opt.lowcut_hz);
  const bool coherent = opt.coherence.kind != wind::CoherenceKind::kNone && opt.points > 1;
  gc.hop_samples =
      std::min(coherent ? kCoherentHighBandHopSamples : kHighBandHopSamples, gc.block_samples / 2);
  gc.seed =
      opt.seed != 0
          ? opt.seed
          : static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count());
  gc.lowcut_hz = opt.lowcut_hz;
  gc.crossover = wind::Crossover::kButterworth2;
  gc.coherence = opt.coherence;
  gc.lateral = opt.lateral;
  gc.spacing_m = opt.spacing_m;
  if (opt.coherence.kind != wind::CoherenceKind::kNone && opt.points > 1) {
    // The high band starts at the cut-off: if neighbours are incoherent there, they are at
    // every frequency the stream carries.
    const double c = wind::neighbour_coherence(opt.coherence, opt.spacing_m, opt.lowcut_hz,
                                               u.mean_speed_ms, u.height_m);
    if (c < wind::kNegligibleCoherence) {
      log::warning("field",
                   "field.spacing_m = {} m is too coarse for {} coherence: neighbouring points "
                   "are only {:.3f} coherent at the {} Hz cut-off at {} m/s, so the field's "
                   "points come out effectively independent",
                   opt.spacing_m, wind::coherence_kind_name(opt.coherence.kind), c, opt.lowcut_hz,
                   u.mean_speed_ms);
    }
  }
  const auto ahead_steps = static_cast<std::size_t>(std::ceil(opt.ahead_s * opt.rate_hz));
  auto high = HighBand::start(gc, u, v, ahead_steps);
  WINDLOG_TRY(high);
  // The low-pass runs on the 1 Hz series.
  auto lp = wind::CausalLowPass::create(opt.lowcut_hz, 1.0);
  if (!lp) return unexpected("low band: " + lp.error().message);
  const auto capacity = static_cast<std::size_t>(std::ceil(opt.history_s * opt.rate_hz)) + 2;
  auto history =
      wind::TaylorHistory::create(opt.points, capacity, dt_s, opt.spacing_m, opt.lateral);
  if (!history) return unexpected("taylor history: " + history.error().message);
  return std::unique_ptr<LiveField>(
      new LiveField(opt, std::move(*high), std::move(*lp), std::move(*history)));
}

LiveField::LiveField(const LiveFieldOptions& opt, std::unique_ptr<HighBand> high,
                     wind::CausalLowPass lp, wind::TaylorHistory history)
    : opt_(opt),
      high_(std::move(high)),
      lowpass_(std::move(lp)),
      history_(std::move(history)),
      epoch_(MonotonicClock::now()),
      dt_s_(1.0 / opt.rate_hz),
      ramp_from_(opt.initial_speed_ms),
      ramp_to_(opt.initial_speed_ms) {}

double LiveField::field_time_s() const {
  return elapsed_s(epoch_);
}

double LiveField::lowband_delay_s() const {
  return lowpass_.group_delay_s() + 1.0;
}

double LiveField::low_band_at(double t_s) const {
  const double a = std::clamp((t_s - ramp_start_s_) / ramp_len_s_, 0.0, 1.0);
  return ramp_from_ + a * (ramp_to_ - ramp_from_);
}

double LiveField::low_band_ms() const {
  return low_band_at(field_time_s());
}

void LiveField::on_sample(double speed_ms) {
  const double now = field_time_s();
  if (last_sample_s_ >= 0) {
    const double gap = now - last_sample_s_;
    sample_interval_s_ += kIntervalSmoothing * (gap - sample_interval_s_);
  }
  last_sample_s_ = now;
  ramp_from_ = low_band_at(now);
  ramp_to_ = lowpass_.step(speed_ms);
  ramp_start_s_ = now;
  ramp_len_s_ = std::clamp(sample_interval_s_, kMinRampS, kMaxRampS);
}

Expected<void, std::string> LiveField::set_models(const wind::SpectrumModel& u,
                                                  const wind::SpectrumModel& v, double crossfade_s,
                                                  bool is_default) {
  if (!HighBand::valid_model(u) || !HighBand::valid_model(v)) {
    return unexpected(std::string("model needs positive mean speed, height and u*"));
  }
  high_->set_models(u, v, crossfade_s);
  model_default_ = is_default;
  return {};
}

void LiveField::advance_to(double t_s, double lag_s) {
  if (any_generated_ && t_s <= generated_until_s_) return;
  std::size_t steps = 0;
  if (!any_generated_ || t_s - generated_until_s_ > opt_.history_s) {
    // Nothing to continue from (start, or nobody watched for longer than the history): fill
    // the history ending at t_s; the generator's own output is continuous regardless. Only as
    // much as this grid reaches back (plus a margin), not all of history_s: the event loop
    // waits for these steps, and generating a minute of a coherent field takes a third of a
    // second, which would stall every stream. The history grows in real time from here.
    // Steps sit on the grid k * dt (see render()).
    const double fill_s = std::min(opt_.history_s, lag_s + kFillMarginS);
    steps = static_cast<std::size_t>(std::ceil(fill_s / dt_s_));
    generated_until_s_ = std::floor(t_s / dt_s_) * dt_s_ - static_cast<double>(steps) * dt_s_;
  } else {
    steps = static_cast<std::size_t>(std::ceil((t_s - generated_until_s_) / dt_s_));
  }
  steps = std::min(steps, kMaxStepsPerAdvance);
  const std::size_t P = opt_.points;
  step_u_.resize(steps * P);
  step_v_.resize(steps * P);
  high_->take(steps, step_u_, step_v_);
  for (std::size_t k = 0; k < steps; ++k) {
    const double t_k = generated_until_s_ + static_cast<double>(k + 1) * dt_s_;
    const auto low = static_cast<float>(low_band_at(t_k));
    for (std::size_t p = 0; p < P; ++p) step_u_[k * P + p] += low;
  }
  auto r = history_.push(steps, step_u_, step_v_);
  if (!r) log::error("field", "history push: {}", r.error().message);
  generated_until_s_ += static_cast<double>(steps) * dt_s_;
  any_generated_ = true;
}

void LiveField::check_grid(const server::GroupKey& key) {
  const std::pair<int, double> lateral{key.grid.ny, key.grid.dy_m};
  if (std::find(checked_grids_.begin(), checked_grids_.end(), lateral) != checked_grids_.end())
    return;
  checked_grids_.push_back(lateral);
  const double width_m = static_cast<double>(key.grid.ny - 1) * key.grid.dy_m;
  const double line_m = static_cast<double>(opt_.points - 1) * opt_.spacing_m;
  if (key.grid.ny > 1 && key.grid.dy_m < opt_.spacing_m) {
    log::warning("field",
                 "a subscription's dy_m = {} m is finer than field.spacing_m = {} m: grid rows "
                 "between two points are interpolated, so they are smoother and more coherent "
                 "than the wind; lower field.spacing_m to resolve the grid",
                 key.grid.dy_m, opt_.spacing_m);
  }
  if (opt_.lateral == wind::LateralDomain::kLine && width_m > line_m) {
    log::warning("field",
                 "a subscription's grid is {} m wide but the field's line is {} m "
                 "(field.points x field.spacing_m): rows beyond it repeat the last point; raise "
                 "field.points or set field.lateral = periodic",
                 width_m, line_m);
  }
}

server::SharedFrame LiveField::render(const server::GroupKey& key, std::uint64_t seq, double t_s) {
  check_grid(key);
  const double factor = wind::scale_to_height(1.0, opt_.sensor_height_m, key.height_m, opt_.alpha);
  const double mean_ms = low_band_at(t_s) * factor;
  const double convect_ms = std::max(mean_ms, kMinConvectionSpeedMs);
  advance_to(t_s, static_cast<double>(key.grid.nx - 1) * key.grid.dx_m / convect_ms);
  const auto cells = static_cast<std::size_t>(key.grid.nx) * static_cast<std::size_t>(key.grid.ny);
  grid_u_.resize(cells);
  grid_v_.resize(cells);
  const wind::TaylorGrid grid{static_cast<std::size_t>(key.grid.nx),
                              static_cast<std::size_t>(key.grid.ny), key.grid.dx_m, key.grid.dy_m};
  // The history is at sensor height; lags are x / U at the target height (where the grass is).
  // Sample at the generator step nearest to t_s (at most half a step away): interpolating
  // between steps in time would low-pass the high band (a half-step blend cancels the Nyquist).
  const double behind_s = std::max(0.0, std::round((generated_until_s_ - t_s) / dt_s_) * dt_s_);
  auto r = history_.sample(grid, convect_ms, behind_s, grid_u_, grid_v_);
  if (!r) {
    log::error("field", "taylor sample: {}", r.error().message);
    return nullptr;
  }
  const auto f = static_cast<float>(factor);
  for (auto& x : grid_u_) x *= f;
  for (auto& x : grid_v_) x *= f;

  protocol::FieldFrameHeader h;
  h.seq = seq;
  h.server_time_us = unix_time_us();
  h.field_time_s = t_s;
  h.nx = static_cast<std::uint16_t>(key.grid.nx);
  h.ny = static_cast<std::uint16_t>(key.grid.ny);
  h.components = key.components;
  h.flags = static_cast<std::uint8_t>((model_default_ ? protocol::kFlagDefaultModel : 0) |
                                      (offline_ ? protocol::kFlagDeviceOffline : 0));
  h.dx_m = static_cast<float>(key.grid.dx_m);
  h.dy_m = static_cast<float>(key.grid.dy_m);
  h.height_m = static_cast<float>(key.height_m);
  h.mean_speed_ms = static_cast<float>(mean_ms);
  h.direction_deg = static_cast<float>(opt_.direction_deg);
  h.rate_hz = static_cast<float>(key.rate_hz);
  h.encoding = key.encoding;
  return std::make_shared<const std::vector<std::byte>>(
      protocol::encode_field_frame(h, grid_u_, grid_v_));
}

}  // namespace windlog::daemon
