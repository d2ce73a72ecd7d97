// windlog fits: the stored Table 3 fits of a session, in window order.
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>

#include "cli/commands.hpp"
#include "cli/store_cli.hpp"
#include "daemon/fit_json.hpp"
#include "store/utc_time.hpp"

namespace windlog::cli {
namespace {

nlohmann::json params_json(const store::OlesenValues& p) {
  return {{"A", finite_or_null(p.a)},
          {"B", finite_or_null(p.b)},
          {"alpha", finite_or_null(p.alpha)},
          {"beta", finite_or_null(p.beta)},
          {"gamma", finite_or_null(p.gamma)}};
}

// The standard errors: the five parameters' and, from schema v3, fm's and gm's.
nlohmann::json std_error_json(const store::FitRow& f) {
  nlohmann::json j = params_json(f.std_error);
  j["fm"] = finite_or_null(f.fm_se);
  j["gm"] = finite_or_null(f.gm_se);
  return j;
}

// A shape parameter for the table: "1.78?" when the window did not identify it (its value is
// then mostly the prior's), else "1.78 " (identified, or not recorded), so that the digits of a
// column stay aligned; "- " for NaN.
std::string shape_cell(double value, const std::optional<bool>& identified) {
  return format_fixed(value, 2) + (identified == false && std::isfinite(value) ? '?' : ' ');
}

nlohmann::json fit_json(const store::FitRow& f) {
  return {{"id", f.id},
          {"window_start_ms", f.window_start_ms},
          {"window_end_ms", f.window_end_ms},
          {"window_end_utc", store::format_utc_ms(f.window_end_ms)},
          {"created_ms", f.created_ms},
          {"stats",
           {{"count", f.sample_count},
            {"mean_speed_ms", finite_or_null(f.mean_speed_ms)},
            {"max_speed_ms", finite_or_null(f.max_speed_ms)},
            {"sigma_ms", finite_or_null(f.sigma_ms)},
            {"ustar_ms", finite_or_null(f.ustar_ms)},
            {"turbulence_intensity", finite_or_null(f.turbulence_intensity)}}},
          {"params", params_json(f.params)},
          {"std_error", std_error_json(f)},
          {"cost", finite_or_null(f.cost)},
          {"logrms_fit", finite_or_null(f.logrms_fit)},
          {"logrms_kaimal", finite_or_null(f.logrms_kaimal)},
          {"fm", finite_or_null(f.fm)},
          {"gm", finite_or_null(f.gm)},
          {"variance_ratio_exact", finite_or_null(f.variance_ratio_exact)},
          {"iterations", f.iterations},
          {"converged", f.converged},
          {"mode", f.mode},
          {"prior", daemon::prior_json(f.prior)},
          {"identified", daemon::identified_json(f.identified)}};
}

}  // namespace

int run_fits(const FitsOptions& opt) {
  auto db = open_for_reading("fits", opt.db);
  if (!db) return kExitFailure;
  if (!load_session("fits", *db, opt.session)) return kExitFailure;
  auto fits = db->list_fits(opt.session);
  if (!fits) return report_store_error("fits", fits.error());

  if (opt.json) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& f : *fits) out.push_back(fit_json(f));
    print_json(out);
    return kExitOk;
  }
  // alpha and gamma take a trailing "?" when the window did not identify them.
  static constexpr std::string_view kRow =
      "{:>5}  {:<24}  {:>5}  {:>6}  {:>10}  {:>10}  {:>7}  {:>6}  {:>6}  {:>5}  {:>6}  {:>8}  "
      "{:>6}  {:>6}  {:>4}  {}\n";
  fmt::print(kRow, "id", "window_end_utc", "n", "U_ms", "A", "B", "fm", "gm", "alpha", "beta",
             "gamma", "cost", "rmsfit", "rmskai", "conv", "mode");
  for (const auto& f : *fits) {
    fmt::print(kRow, f.id, store::format_utc_ms(f.window_end_ms), f.sample_count,
               format_fixed(f.mean_speed_ms, 2), format_fixed(f.params.a, 0),
               format_fixed(f.params.b, 0), format_fixed(f.fm, 4), format_fixed(f.gm, 3),
               shape_cell(f.params.alpha, f.identified.alpha), format_fixed(f.params.beta, 2),
               shape_cell(f.params.gamma, f.identified.gamma), format_fixed(f.cost, 3),
               format_fixed(f.logrms_fit, 3), format_fixed(f.logrms_kaimal, 3),
               f.converged ? "yes" : "no", f.mode);
  }
  return kExitOk;
}

}  // namespace windlog::cli
