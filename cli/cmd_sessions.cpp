// windlog sessions: one line (or JSON object) per recorded session.
#include <fmt/format.h>

#include <cstdio>
#include <limits>

#include "cli/commands.hpp"
#include "cli/store_cli.hpp"
#include "store/utc_time.hpp"

namespace windlog::cli {
namespace {

nlohmann::json session_json(const store::SessionRow& s) {
  auto opt_int = [](const std::optional<std::int64_t>& v) {
    return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
  };
  return {
      {"id", s.id},
      {"started_ms", s.info.started_ms},
      {"started_utc", store::format_utc_ms(s.info.started_ms)},
      {"ended_ms", opt_int(s.ended_ms)},
      {"ended_utc", s.ended_ms ? nlohmann::json(store::format_utc_ms(*s.ended_ms)) : nullptr},
      {"open", !s.ended_ms.has_value()},
      {"duration_ms", s.duration_ms()},
      {"samples", s.sample_count},
      {"mean_speed_ms",
       finite_or_null(s.mean_speed_ms.value_or(std::numeric_limits<double>::quiet_NaN()))},
      {"first_t_ms", opt_int(s.first_t_ms)},
      {"last_t_ms", opt_int(s.last_t_ms)},
      {"site", s.info.site},
      {"height_m", s.info.height_m},
      {"roughness_m", s.info.roughness_m},
      {"terrain", s.info.terrain},
      {"device_path", s.info.device_path},
      {"vid_pid", s.info.vid_pid},
      {"serial", s.info.serial},
      {"notes", s.info.notes},
  };
}

}  // namespace

int run_sessions(const SessionsOptions& opt) {
  auto db = open_for_reading("sessions", opt.db);
  if (!db) return kExitFailure;
  auto rows = db->list_sessions();
  if (!rows) return report_store_error("sessions", rows.error());

  if (opt.json) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& s : *rows) out.push_back(session_json(s));
    print_json(out);
    return kExitOk;
  }
  fmt::print("{:>4}  {:<24}  {:<24}  {:>10}  {:>9}  {:>8}  {}\n", "id", "started_utc", "ended_utc",
             "duration", "samples", "mean_ms", "site");
  for (const auto& s : *rows) {
    fmt::print("{:>4}  {:<24}  {:<24}  {:>10}  {:>9}  {:>8}  {}\n", s.id,
               store::format_utc_ms(s.info.started_ms),
               s.ended_ms ? store::format_utc_ms(*s.ended_ms) : std::string("open"),
               format_duration(s.duration_ms()), s.sample_count,
               s.mean_speed_ms ? format_fixed(*s.mean_speed_ms, 3) : std::string("-"), s.info.site);
  }
  return kExitOk;
}

}  // namespace windlog::cli
