#pragma once
// Refits off the event loop: one worker thread with its own wind::RefitChain (FFTW plan, Ceres
// state and the sequential posterior stay on that thread). submit() copies the window; the
// outcome is posted back to the loop's io_context, where the daemon stores it and swaps the
// model. One fit at a time: a submit while busy is refused (the caller counts it and tries at
// the next sample, with the samples since the last fit).

#include "common/net.hpp"

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <cstdint>
#include <functional>
#include <memory>
#include <thread>
#include <vector>

#include "common/expected.hpp"
#include "wind/fit.hpp"
#include "wind/refit_chain.hpp"

namespace windlog::daemon {

struct RefitOutcome {
  Expected<wind::FitResult, wind::FitError> result;
  std::int64_t window_start_ms = 0, window_end_ms = 0;
  std::size_t samples = 0;
  double elapsed_s = 0;  // wall time of the fit on the worker
};

class Refitter {
 public:
  using Done = std::function<void(RefitOutcome)>;

  // options.prior is the base prior; sequential says whether each fit's posterior becomes the
  // next window's prior (wind/refit_chain.hpp).
  Refitter(boost::asio::io_context& loop, std::size_t window_samples, wind::FitOptions options,
           wind::SequentialOptions sequential);
  ~Refitter();  // finishes the fit in progress, drops its outcome, joins
  Refitter(const Refitter&) = delete;
  Refitter& operator=(const Refitter&) = delete;

  // False (and nothing queued) while a fit is running or speeds has the wrong length.
  // new_samples: the samples of `speeds` that were not in the previous submitted window.
  bool submit(std::vector<double> speeds, std::size_t new_samples, std::int64_t start_ms,
              std::int64_t end_ms, Done done);
  // A fit is running (its outcome not yet handled on the loop).
  bool busy() const { return busy_; }

 private:
  boost::asio::io_context& loop_;
  const std::size_t window_;
  const wind::FitOptions options_;
  const wind::SequentialOptions sequential_;
  boost::asio::io_context worker_io_;
  boost::asio::executor_work_guard<boost::asio::io_context::executor_type> work_;
  std::shared_ptr<bool> alive_;              // the loop-side completion checks it
  bool busy_ = false;                        // loop thread only
  std::unique_ptr<wind::RefitChain> chain_;  // worker thread only
  std::thread thread_;
};

}  // namespace windlog::daemon
