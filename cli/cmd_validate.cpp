// windlog validate: out-of-sample scores of the spectrum predictors (wind/validate.hpp) over a
// recorded session or a CSV series: each predictor made from window k is scored on window k+1.
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "cli/commands.hpp"
#include "cli/refit_session.hpp"
#include "cli/store_cli.hpp"
#include "common/csv_series.hpp"
#include "wind/profile.hpp"
#include "wind/validate.hpp"

namespace windlog::cli {
namespace {

// The series and the site it was measured at.
struct Series {
  std::vector<double> speed_ms;
  double dt_s = 1, height_m = 0, roughness_m = 0;
  std::string terrain;
  nlohmann::json data;  // the "data" object of the JSON output
  std::string label;    // for the table's header line
};

int usage(const std::string& message) {
  std::fprintf(stderr, "windlog validate: %s\n", message.c_str());
  return kExitUsage;
}

// The Table 2 terrain of --terrain (checked), else fallback.
std::optional<std::string> terrain_flag(const ValidateCommandOptions& opt, std::string fallback) {
  if (!opt.terrain) return fallback;
  if (!wind::terrain_by_name(*opt.terrain)) return std::nullopt;
  return *opt.terrain;
}

int read_csv(const ValidateCommandOptions& opt, Series& s) {
  if (!opt.height_m || !opt.roughness_m) return usage("--csv needs --height and --roughness");
  const auto series = csv::read_series_file(opt.csv_path, opt.column);
  if (!series) return usage(series.error().describe(opt.csv_path));
  s.speed_ms = series->values;
  s.dt_s = opt.dt_s.value_or(1.0);
  s.height_m = *opt.height_m;
  s.roughness_m = *opt.roughness_m;
  if (!(s.dt_s > 0) || !std::isfinite(s.dt_s))
    return usage(fmt::format("--dt {}: must be > 0", s.dt_s));
  if (!(s.roughness_m > 0) || !(s.height_m > s.roughness_m)) {
    return usage(
        fmt::format("--height {} must be above --roughness {} > 0", s.height_m, s.roughness_m));
  }
  const auto terrain = terrain_flag(opt, prior_terrain("", s.roughness_m));
  if (!terrain) return usage("--terrain '" + *opt.terrain + "': not city, suburban, open or sea");
  s.terrain = *terrain;
  s.data = {{"source", "csv"}, {"path", opt.csv_path}, {"column", series->column}};
  s.label = fmt::format("{} (column {})", opt.csv_path, series->column);
  return kExitOk;
}

int read_session(const ValidateCommandOptions& opt, Series& s) {
  if (opt.column || opt.dt_s || opt.height_m || opt.roughness_m) {
    return usage("--column, --dt, --height and --roughness go with --csv, not a SESSION");
  }
  auto db = open_for_reading("validate", opt.db);
  if (!db) return kExitFailure;
  auto session = load_session("validate", *db, *opt.session);
  if (!session) return kExitFailure;
  s.height_m = session->info.height_m;
  s.roughness_m = session->info.roughness_m;
  if (!(s.height_m > s.roughness_m)) {
    return usage(fmt::format("session {} has height {} m <= roughness {} m", *opt.session,
                             s.height_m, s.roughness_m));
  }
  const auto terrain = terrain_flag(opt, prior_terrain(session->info.terrain, s.roughness_m));
  if (!terrain) return usage("--terrain '" + *opt.terrain + "': not city, suburban, open or sea");
  s.terrain = *terrain;
  SpacingMedian spacing;
  s.speed_ms.reserve(static_cast<std::size_t>(session->sample_count));
  auto scanned = db->scan_samples(*opt.session, {}, [&](const store::SampleRow& r) {
    s.speed_ms.push_back(r.speed_ms);
    spacing.add(r.t_ms);
    return true;
  });
  if (!scanned) return report_store_error("validate", scanned.error());
  s.dt_s = spacing.median_s().value_or(1.0);  // one sample or none: too short anyway
  s.data = {{"source", "session"}, {"session", *opt.session}};
  s.label = fmt::format("session {}", *opt.session);
  return kExitOk;
}

void print_table(const Series& s, const ValidateCommandOptions& opt, const ResolvedPrior& prior,
                 const wind::ValidateReport& report) {
  fmt::print("windlog validate: {}, {} samples, dt {} s, z {} m, z0 {} m, terrain {}\n", s.label,
             s.speed_ms.size(), s.dt_s, s.height_m, s.roughness_m, s.terrain);
  fmt::print("window {}, step {}: {} windows, {} pairs; prior {}; sequential {}; preset {}\n",
             opt.window, opt.step, report.windows, report.pairs.size(), describe_prior(prior.prior),
             prior.sequential.enabled ? fmt::format("forgetting {}", prior.sequential.forgetting)
                                      : std::string("off"),
             prior.preset);
  static constexpr std::string_view kRow = "{:<16}  {:>5}  {:>10}  {:>8}  {:>10}\n";
  fmt::print(kRow, "predictor", "pairs", "median_dex", "mean_dex", "near_bound");
  for (std::size_t p = 0; p < wind::kPredictorCount; ++p) {
    const wind::PredictorSummary& sum = report.summary[p];
    fmt::print(kRow, wind::predictor_name(static_cast<wind::Predictor>(p)), sum.windows,
               format_fixed(sum.median_dex, 4), format_fixed(sum.mean_dex, 4),
               format_fixed(sum.near_bound_fraction, 2));
  }
}

nlohmann::json report_json(const Series& s, const ValidateCommandOptions& opt,
                           const ResolvedPrior& prior, const wind::ValidateReport& report) {
  nlohmann::json data = s.data;
  data["samples"] = s.speed_ms.size();
  data["dt_s"] = s.dt_s;
  data["height_m"] = s.height_m;
  data["roughness_m"] = s.roughness_m;
  data["terrain"] = s.terrain;
  nlohmann::json predictors = nlohmann::json::object();
  for (std::size_t p = 0; p < wind::kPredictorCount; ++p) {
    const wind::PredictorSummary& sum = report.summary[p];
    predictors[std::string(wind::predictor_name(static_cast<wind::Predictor>(p)))] = {
        {"pairs", sum.windows},
        {"median_dex", finite_or_null(sum.median_dex)},
        {"mean_dex", finite_or_null(sum.mean_dex)},
        {"near_bound_fraction", finite_or_null(sum.near_bound_fraction)}};
  }
  nlohmann::json pairs = nlohmann::json::array();
  for (const wind::WindowScore& w : report.pairs) {
    nlohmann::json scores = nlohmann::json::object();
    for (std::size_t p = 0; p < wind::kPredictorCount; ++p) {
      scores[std::string(wind::predictor_name(static_cast<wind::Predictor>(p)))] =
          finite_or_null(w.score_dex[p]);
    }
    pairs.push_back({{"start", w.start}, {"scores", std::move(scores)}});
  }
  return {{"data", std::move(data)},
          {"window", opt.window},
          {"step", opt.step},
          {"windows", report.windows},
          {"prior", prior_json(prior.prior)},
          {"sequential",
           {{"enabled", prior.sequential.enabled}, {"forgetting", prior.sequential.forgetting}}},
          {"preset", prior.preset},
          {"predictors", std::move(predictors)},
          {"pairs", std::move(pairs)}};
}

}  // namespace

int run_validate(const ValidateCommandOptions& opt) {
  if (opt.session.has_value() == !opt.csv_path.empty()) {
    return usage("give a SESSION or --csv FILE (one of them)");
  }
  if (opt.window < static_cast<std::int64_t>(wind::kMinFitSamples)) {
    return usage(fmt::format("--window {}: at least {} samples", opt.window, wind::kMinFitSamples));
  }
  if (opt.step < 1) return usage(fmt::format("--step {}: at least 1 sample", opt.step));
  // The flags' own checks do not depend on the terrain: refuse bad ones before reading.
  if (auto early = resolve_prior_flags(opt.prior, ""); !early) return usage(early.error());
  Series s;
  const int read = opt.session ? read_session(opt, s) : read_csv(opt, s);
  if (read != kExitOk) return read;
  auto prior = resolve_prior_flags(opt.prior, s.terrain);
  if (!prior) return usage(prior.error());

  wind::ValidateOptions vo;
  vo.window_samples = static_cast<std::size_t>(opt.window);
  vo.step_samples = static_cast<std::size_t>(opt.step);
  vo.fit.dt_s = s.dt_s;
  vo.fit.height_m = s.height_m;
  vo.fit.roughness_m = s.roughness_m;
  vo.fit.prior = prior->prior;
  vo.sequential = prior->sequential;
  vo.preset = *wind::prior_preset_params(prior->preset, s.terrain);
  const auto report = wind::validate_series(s.speed_ms, vo);
  if (!report) return usage(report.error().message);
  if (opt.json) {
    print_json(report_json(s, opt, *prior, *report));
  } else {
    print_table(s, opt, *prior, *report);
  }
  return kExitOk;
}

}  // namespace windlog::cli
