#pragma once
// Runs the stream generator (wind/stream.hpp) on its own thread, a little ahead of the field
// clock, so its occasional large FFT block never stalls the event loop: the loop takes ready
// time steps from a bounded buffer. Model swaps are handed over and applied by the worker before
// the next steps it generates (so they start at most `ahead_steps` late).

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <thread>

#include "common/expected.hpp"
#include "wind/models.hpp"
#include "wind/stream.hpp"

namespace windlog::daemon {

class HighBand {
 public:
  // Starts the worker and waits until ahead_steps are ready. Fails like StreamGenerator::create.
  static Expected<std::unique_ptr<HighBand>, std::string> start(
      const wind::StreamGenerator::Config& config, const wind::SpectrumModel& u_model,
      const wind::SpectrumModel& v_model, std::size_t ahead_steps);
  ~HighBand();  // stops and joins the worker
  HighBand(const HighBand&) = delete;
  HighBand& operator=(const HighBand&) = delete;

  std::size_t points() const { return points_; }

  // The next n time steps, time-major (u[k * points + p]); spans hold n * points values. Waits
  // only if the worker fell behind (a machine too slow for the configured field).
  void take(std::size_t n, std::span<float> u, std::span<float> v);

  // Queue a swap (variance-preserving cross-fade over crossfade_s). Models must be valid
  // (positive mean speed and height): check with valid_model first.
  void set_models(const wind::SpectrumModel& u, const wind::SpectrumModel& v, double crossfade_s);

  static bool valid_model(const wind::SpectrumModel& m);

 private:
  HighBand(wind::StreamGenerator gen, std::size_t ahead_steps);
  void run();
  static void warn_if_clipped(const wind::StreamGenerator& gen, std::size_t before);

  struct Swap {
    wind::SpectrumModel u, v;
    double crossfade_s;
  };

  wind::StreamGenerator gen_;  // used by the worker only (after start)
  const std::size_t points_;
  const std::size_t ahead_steps_;
  std::mutex mutex_;
  std::condition_variable wake_worker_, wake_reader_;
  std::deque<float> u_, v_;  // ready steps, time-major
  std::optional<Swap> swap_;
  bool stop_ = false;
  std::thread worker_;
};

}  // namespace windlog::daemon
