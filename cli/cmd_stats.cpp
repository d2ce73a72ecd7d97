// windlog stats: the Table 1 row (wind::window_stats) of a whole session and of each
// consecutive window of --window samples, with the session's height and roughness.
#include <fmt/format.h>

#include <cstdio>
#include <vector>

#include "cli/commands.hpp"
#include "cli/store_cli.hpp"
#include "store/utc_time.hpp"
#include "wind/stats.hpp"

namespace windlog::cli {
namespace {

nlohmann::json stats_json(const wind::WindowStats& w) {
  return {{"count", w.count},
          {"mean_speed_ms", finite_or_null(w.mean_speed_ms)},
          {"max_speed_ms", finite_or_null(w.max_speed_ms)},
          {"sigma_ms", finite_or_null(w.sigma_ms)},
          {"ustar_ms", finite_or_null(w.ustar_ms)},
          {"turbulence_intensity", finite_or_null(w.turbulence_intensity)}};
}

void print_row(const std::string& label, const std::string& start, const wind::WindowStats& w) {
  fmt::print("{:>6}  {:<24}  {:>8}  {:>7}  {:>7}  {:>7}  {:>7}  {:>6}\n", label, start, w.count,
             format_fixed(w.mean_speed_ms, 3), format_fixed(w.max_speed_ms, 3),
             format_fixed(w.sigma_ms, 3), format_fixed(w.ustar_ms, 3),
             format_fixed(w.turbulence_intensity, 3));
}

}  // namespace

int run_stats(const StatsOptions& opt) {
  auto db = open_for_reading("stats", opt.db);
  if (!db) return kExitFailure;
  auto session = load_session("stats", *db, opt.session);
  if (!session) return kExitFailure;
  const double z_m = session->info.height_m, z0_m = session->info.roughness_m;
  if (!(z_m > z0_m)) {
    std::fprintf(stderr, "windlog stats: session %lld has height %g m <= roughness %g m\n",
                 static_cast<long long>(opt.session), z_m, z0_m);
    return kExitUsage;
  }
  // The whole-session row needs every speed at once: 8 bytes per sample (a day is 0.7 MB).
  std::vector<double> speeds;
  std::vector<std::int64_t> window_start_ms;
  speeds.reserve(static_cast<std::size_t>(session->sample_count));
  const auto window = static_cast<std::size_t>(opt.window);
  auto scanned = db->scan_samples(opt.session, {}, [&](const store::SampleRow& r) {
    if (speeds.size() % window == 0) window_start_ms.push_back(r.t_ms);
    speeds.push_back(r.speed_ms);
    return true;
  });
  if (!scanned) return report_store_error("stats", scanned.error());

  const std::span<const double> all(speeds);
  const wind::WindowStats total = wind::window_stats(all, z_m, z0_m);
  const std::size_t full_windows = speeds.size() / window;
  std::vector<wind::WindowStats> per_window;
  for (std::size_t i = 0; i < full_windows; ++i) {
    per_window.push_back(wind::window_stats(all.subspan(i * window, window), z_m, z0_m));
  }

  if (opt.json) {
    nlohmann::json windows = nlohmann::json::array();
    for (std::size_t i = 0; i < full_windows; ++i) {
      nlohmann::json w = stats_json(per_window[i]);
      w["index"] = i;
      w["start_ms"] = window_start_ms[i];
      windows.push_back(std::move(w));
    }
    nlohmann::json out = {{"session", opt.session},
                          {"height_m", z_m},
                          {"roughness_m", z0_m},
                          {"window_samples", opt.window},
                          {"total", stats_json(total)},
                          {"windows", std::move(windows)},
                          {"remainder_samples", speeds.size() - full_windows * window}};
    print_json(out);
    return kExitOk;
  }
  fmt::print("session {}  z = {} m  z0 = {} m  window = {} samples\n", opt.session, z_m, z0_m,
             opt.window);
  fmt::print("{:>6}  {:<24}  {:>8}  {:>7}  {:>7}  {:>7}  {:>7}  {:>6}\n", "window", "start_utc",
             "count", "U_ms", "Umax_ms", "sigma", "ustar", "I_u");
  print_row("all", speeds.empty() ? "-" : store::format_utc_ms(window_start_ms.front()), total);
  for (std::size_t i = 0; i < full_windows; ++i) {
    print_row(std::to_string(i), store::format_utc_ms(window_start_ms[i]), per_window[i]);
  }
  return kExitOk;
}

}  // namespace windlog::cli
