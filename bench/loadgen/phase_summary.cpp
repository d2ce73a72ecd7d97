#include "bench/loadgen/phase_summary.hpp"

#include <algorithm>
#include <cmath>

namespace windlog::loadgen {

double percentile(std::vector<std::int32_t>& v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q / 100.0 * static_cast<double>(v.size())));
  return v[std::clamp<std::size_t>(rank, 1, v.size()) - 1];
}

PhaseSummary summarize(std::vector<ClientResult> results, double measure_s) {
  PhaseSummary s;
  s.clients = static_cast<int>(results.size());
  std::vector<std::int32_t> latency;
  std::vector<double> fps;
  for (auto& r : results) {
    s.subscribed += r.subscribed ? 1 : 0;
    if (!r.error.empty() || !r.subscribed) {
      ++s.with_errors;
      if (s.first_error.empty()) s.first_error = r.error.empty() ? "never subscribed" : r.error;
    }
    if (r.slow) {
      s.slow_seq_gap_frames = r.seq_gap_frames_total;
      s.slow_dropped_reported = r.dropped_reported_total;
      continue;
    }
    fps.push_back(static_cast<double>(r.frames) / measure_s);
    latency.insert(latency.end(), r.latency_us.begin(), r.latency_us.end());
    s.seq_gap_frames += r.seq_gap_frames;
    s.dropped_reported += r.dropped_reported;
    s.bad_frames += r.bad_frames;
  }
  if (!fps.empty()) {
    std::sort(fps.begin(), fps.end());
    for (double f : fps) s.fps_total += f;
    s.fps_client_min = fps.front();
    s.fps_client_median = fps[fps.size() / 2];
  }
  s.latency_p50_ms = percentile(latency, 50) / 1000.0;
  s.latency_p99_ms = percentile(latency, 99) / 1000.0;
  s.latency_max_ms = latency.empty() ? 0 : latency.back() / 1000.0;
  return s;
}

}  // namespace windlog::loadgen
