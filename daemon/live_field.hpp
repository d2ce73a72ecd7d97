#pragma once
// The live wind field (docs/protocol.md section 8): the measured low band (a causal 2nd-order
// Butterworth low-pass of the 1 Hz speed, shared by every point) plus the model's high band
// (HighBand, generated ahead on a worker), kept as a Taylor history at the sensor height and
// sampled on each subscription group's grid, then scaled to the group's height with the power
// law. Implements the hub's FrameSource; runs on the event loop's thread.

#include <chrono>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/expected.hpp"
#include "daemon/high_band.hpp"
#include "daemon/live_field_options.hpp"
#include "daemon/server/subscriber.hpp"
#include "wind/lowband.hpp"
#include "wind/models.hpp"
#include "wind/taylor.hpp"

namespace windlog::daemon {

inline constexpr double kMinConvectionSpeedMs = 0.1;

class LiveField : public server::FrameSource {
 public:
  static Expected<std::unique_ptr<LiveField>, std::string> create(const LiveFieldOptions& opt,
                                                                  const wind::SpectrumModel& u,
                                                                  const wind::SpectrumModel& v);

  // A new 1 Hz sample arrived now (wall clock). The low band ramps from its current value to the
  // new filter output over the measured sample interval, so it stays continuous; with
  // --sample-clock frames and a fast simulator it therefore follows the samples' pace.
  void on_sample(double speed_ms);
  void set_device_offline(bool offline) { offline_ = offline; }
  // Cross-fade to new models (invalid ones are refused with a message).
  Expected<void, std::string> set_models(const wind::SpectrumModel& u, const wind::SpectrumModel& v,
                                         double crossfade_s, bool is_default);

  double lowband_delay_s() const;  // filter group delay + one sample interval
  double low_band_ms() const;      // current low-band speed at sensor height
  bool model_is_default() const { return model_default_; }

  double field_time_s() const override;
  server::SharedFrame render(const server::GroupKey& key, std::uint64_t seq, double t_s) override;

 private:
  LiveField(const LiveFieldOptions& opt, std::unique_ptr<HighBand> high, wind::CausalLowPass lp,
            wind::TaylorHistory history);
  double low_band_at(double t_s) const;
  // Logs, once per lateral grid shape, a grid finer than the points or wider than their line.
  void check_grid(const server::GroupKey& key);
  // Generates up to t_s; after a (re)start, lag_s (the grid's farthest x / U) says how much
  // history to make at once.
  void advance_to(double t_s, double lag_s);

  LiveFieldOptions opt_;
  std::unique_ptr<HighBand> high_;
  wind::CausalLowPass lowpass_;
  wind::TaylorHistory history_;
  std::chrono::steady_clock::time_point epoch_;
  double dt_s_;
  double generated_until_s_ = 0;  // field time of the newest step in history_
  bool any_generated_ = false;
  // Low band ramp: from ramp_from_ at ramp_start_s_ to ramp_to_ over ramp_len_s_.
  double ramp_from_, ramp_to_, ramp_start_s_ = 0, ramp_len_s_ = 1;
  double last_sample_s_ = -1;
  double sample_interval_s_ = 1;  // smoothed wall time between samples
  bool offline_ = false;
  bool model_default_ = true;
  std::vector<float> step_u_, step_v_, grid_u_, grid_v_;
  std::vector<std::pair<int, double>> checked_grids_;  // (ny, dy_m) already checked
};

}  // namespace windlog::daemon
