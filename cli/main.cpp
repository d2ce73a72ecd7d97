// windlog: query, fit and synthesize wind records. The only translation unit that includes CLI11.
#include <CLI/CLI.hpp>

#include <cstdlib>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "common/version.hpp"

namespace {

// The prior flags of docs/cli.md ("Prior flags") on cmd; --no-sequential and --forgetting only
// where a chain of windows is fitted (sequential). Returns the options, e.g. for needs().
std::vector<CLI::Option*> add_prior_flags(CLI::App* cmd, windlog::cli::PriorFlags& p,
                                          bool sequential) {
  std::vector<CLI::Option*> added;
  std::vector<std::string> names(std::begin(windlog::cli::kPriorNames),
                                 std::end(windlog::cli::kPriorNames));
  added.push_back(cmd->add_option("--prior", p.prior,
                                  "Prior of the fit: preset (the terrain's Table 3 case, or "
                                  "Kaimal), kaimal, case1, case2, case3, or none (free fit)")
                      ->check(CLI::IsMember(names))
                      ->capture_default_str());
  added.push_back(cmd->add_option("--prior-centre", p.centre,
                                  "ALPHA,GAMMA: centre the prior here instead of the preset"));
  added.push_back(cmd->add_option("--prior-sd", p.sd, "sd of ln alpha and ln gamma in the prior")
                      ->capture_default_str());
  added.push_back(cmd->add_option("--prior-peak-sd", p.peak_sd,
                                  "sd of ln f_m and ln G_m around the preset's peak (0: none)")
                      ->capture_default_str());
  if (sequential) {
    added.push_back(cmd->add_flag_callback(
        "--no-sequential", [&p] { p.sequential = false; },
        "Fit every window with the base prior, not the previous window's posterior"));
    added.push_back(cmd->add_option("--forgetting", p.forgetting,
                                    "Share of a window's information kept into the next, (0, 1]")
                        ->capture_default_str());
  }
  return added;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace windlog::cli;
  CLI::App app{"windlog: query, fit and synthesize wind records (windlogd)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("windlog " WINDLOG_VERSION));
  int rc = kExitOk;

  // ---- section: science ----------------------------------------------------------------------
  PaperOptions paper;
  auto* paper_cmd = app.add_subcommand("paper", "Recompute the paper's Tables 1 and 3");
  paper_cmd->add_flag("--json", paper.json, "Print JSON");
  paper_cmd->callback([&] { rc = run_paper(paper); });

  FitCommandOptions fit;
  auto* fit_cmd = app.add_subcommand("fit", "Fit the Olesen spectrum (Eq. 9) to one CSV series");
  fit_cmd->add_option("--csv", fit.csv_path, "CSV file with a header row")->required();
  fit_cmd->add_option("--column", fit.column,
                      "Column to read (default: speed_ms, else first numeric)");
  fit_cmd->add_option("--dt", fit.dt_s, "Sample interval in s")->capture_default_str();
  fit_cmd->add_option("--height", fit.height_m, "Sensor height z in m")->required();
  fit_cmd->add_option("--roughness", fit.roughness_m, "Roughness length z0 in m")->required();
  fit_cmd->add_option("--mode", fit.mode, "free: fit A,B,alpha,gamma; paper: pin the peak")
      ->check(CLI::IsMember({"free", "paper"}))
      ->capture_default_str();
  fit_cmd->add_flag("--integral", fit.integral, "Add the in-band variance residual (IV)");
  fit_cmd->add_option("--bins-per-decade", fit.bins_per_decade, "Log bins per decade")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  fit_cmd->add_flag("--hann", fit.hann, "Apply a Hann window to the periodogram");
  fit_cmd->add_option("--detrend", fit.detrend, "mean or linear")
      ->check(CLI::IsMember({"mean", "linear"}))
      ->capture_default_str();
  fit_cmd->add_option("--terrain", fit.terrain,
                      "Table 2 terrain of the prior's preset (default: nearest the roughness)");
  add_prior_flags(fit_cmd, fit.prior, false);
  fit_cmd->add_flag("--json", fit.json, "Print one JSON object");
  fit_cmd->callback([&] { rc = run_fit(fit); });

  // ---- section: store ------------------------------------------------------------------------
  const std::string db_default = default_db_path();
  auto add_db = [&](CLI::App* cmd, std::string& db) {
    db = db_default;
    cmd->add_option("--db", db, "Database file (env WINDLOG_DB)")->capture_default_str();
  };
  SessionsOptions sessions;
  auto* sessions_cmd = app.add_subcommand("sessions", "List recorded sessions");
  add_db(sessions_cmd, sessions.db);
  sessions_cmd->add_flag("--json", sessions.json, "Print JSON");
  sessions_cmd->callback([&] { rc = run_sessions(sessions); });

  StatsOptions stats;
  auto* stats_cmd = app.add_subcommand("stats", "Table 1 statistics of a session, per window");
  add_db(stats_cmd, stats.db);
  stats_cmd->add_option("SESSION", stats.session, "Session id")->required();
  stats_cmd->add_option("--window", stats.window, "Samples per window")
      ->capture_default_str()
      ->check(CLI::Range(std::int64_t{2}, std::int64_t{1} << 30));
  stats_cmd->add_flag("--json", stats.json, "Print JSON");
  stats_cmd->callback([&] { rc = run_stats(stats); });

  FitsOptions fits;
  auto* fits_cmd = app.add_subcommand("fits", "Table 3 fits of a session over time");
  add_db(fits_cmd, fits.db);
  fits_cmd->add_option("SESSION", fits.session, "Session id")->required();
  fits_cmd->add_flag("--json", fits.json, "Print JSON");
  fits_cmd->callback([&] { rc = run_fits(fits); });

  EventsOptions events;
  auto* events_cmd = app.add_subcommand("events", "Events of a session");
  add_db(events_cmd, events.db);
  events_cmd->add_option("SESSION", events.session, "Session id")->required();
  events_cmd->add_flag("--json", events.json, "Print JSON");
  events_cmd->callback([&] { rc = run_events(events); });

  ExportOptions exp;
  auto* export_cmd = app.add_subcommand("export", "Stream a session's samples as CSV or JSON");
  add_db(export_cmd, exp.db);
  export_cmd->add_option("SESSION", exp.session, "Session id")->required();
  export_cmd->add_option("--from", exp.from, "First t (epoch ms or ISO-8601 UTC), inclusive");
  export_cmd->add_option("--to", exp.to, "Last t (epoch ms or ISO-8601 UTC), exclusive");
  export_cmd->add_option("--format", exp.format, "csv or json")
      ->capture_default_str()
      ->check(CLI::IsMember({"csv", "json"}));
  export_cmd->callback([&] { rc = run_export(exp); });

  ValidateCommandOptions val;
  auto* validate_cmd = app.add_subcommand(
      "validate", "Score spectrum predictors out of sample over a session or a CSV series");
  add_db(validate_cmd, val.db);
  auto* val_session = validate_cmd->add_option("SESSION", val.session, "Session id");
  auto* val_csv = validate_cmd->add_option("--csv", val.csv_path, "CSV file instead of a session");
  val_session->excludes(val_csv);
  validate_cmd->add_option("--column", val.column,
                           "--csv: column to read (default: speed_ms, else first numeric)");
  validate_cmd->add_option("--dt", val.dt_s, "--csv: sample interval in s (default 1)");
  validate_cmd->add_option("--height", val.height_m, "--csv: sensor height z in m");
  validate_cmd->add_option("--roughness", val.roughness_m, "--csv: roughness length z0 in m");
  validate_cmd->add_option("--terrain", val.terrain,
                           "Table 2 terrain of the preset (default: the session's, else "
                           "nearest the roughness)");
  validate_cmd->add_option("--window", val.window, "Samples per window")->capture_default_str();
  validate_cmd->add_option("--step", val.step, "Samples between window starts")
      ->capture_default_str();
  add_prior_flags(validate_cmd, val.prior, true);
  validate_cmd->add_flag("--json", val.json, "Print JSON");
  validate_cmd->callback([&] { rc = run_validate(val); });

  RefitCommandOptions refit;
  auto* refit_cmd =
      app.add_subcommand("refit", "Recompute a recorded session's fits as windlogd makes them");
  add_db(refit_cmd, refit.db);
  refit_cmd->add_option("SESSION", refit.session, "Session id")->required();
  refit_cmd->add_option("--window", refit.window, "Samples per fit window")->capture_default_str();
  refit_cmd->add_option("--every", refit.every, "Refit after this many new samples")
      ->capture_default_str();
  refit_cmd->add_flag("--replace", refit.replace, "Delete the session's old fits first");
  add_prior_flags(refit_cmd, refit.prior, true);
  refit_cmd->add_flag("--json", refit.json, "Print the result as JSON");
  refit_cmd->callback([&] { rc = run_refit(refit); });

  ImportOptions imp;
  auto* import_cmd = app.add_subcommand("import", "Load a CSV series as a new session");
  add_db(import_cmd, imp.db);
  import_cmd->add_option("FILE", imp.file, "CSV file with speed_ms [, t_ms | t_s, temp_c]")
      ->required();
  import_cmd->add_option("--site", imp.site, "Site name")->required();
  import_cmd->add_option("--height", imp.height_m, "Sensor height above ground, m")
      ->required()
      ->check(CLI::PositiveNumber);
  import_cmd->add_option("--roughness", imp.roughness_m, "Roughness length z0, m")
      ->required()
      ->check(CLI::PositiveNumber);
  import_cmd->add_option("--dt", imp.dt_s, "Sample spacing without a time column, s")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  import_cmd->add_option("--terrain", imp.terrain, "Terrain label (e.g. suburban)");
  import_cmd->add_option("--start", imp.start, "Time of t_s = 0 / the first row (default now)");
  auto* imp_refit = import_cmd->add_flag(
      "--refit", imp.refit, "Then fit the new session as windlogd would (see windlog refit)");
  for (CLI::Option* o : add_prior_flags(import_cmd, imp.prior, true)) o->needs(imp_refit);
  import_cmd->add_flag("--json", imp.json, "Print the result as JSON");
  import_cmd->callback([&] { rc = run_import(imp); });

  // ---- section: meter ------------------------------------------------------------------------
  MonitorOptions mon;
  auto* monitor_cmd =
      app.add_subcommand("monitor", "Show what the meter sends, one line per reading");
  auto* mon_port = monitor_cmd->add_option("--port", mon.port, "Serial port path, or auto");
  auto* mon_replay =
      monitor_cmd->add_option("--replay", mon.replay, "Decode a capture file instead of a port");
  mon_port->excludes(mon_replay);
  monitor_cmd->add_option("--vid-pid", mon.vid_pid,
                          "--port auto: adapters to prefer, e.g. 0403:6001,10c4:ea60");
  monitor_cmd->add_option("--count", mon.count, "Exit after N lines (0: run until SIGINT)")
      ->check(CLI::NonNegativeNumber);
  monitor_cmd->add_option("--timeout", mon.timeout_s, "Give up after S seconds (exit 1)")
      ->check(CLI::NonNegativeNumber);
  monitor_cmd->add_flag("--json", mon.json, "One JSON object per line; counters last");
  monitor_cmd->add_flag("--samples", mon.samples, "Print the 1 Hz samples, not the readings");
  monitor_cmd->add_option("--sample-clock", mon.sample_clock, "With --samples: host or frames")
      ->check(CLI::IsMember({"host", "frames"}))
      ->capture_default_str();
  monitor_cmd->callback([&] { rc = run_monitor(mon); });

  PortsOptions ports;
  auto* ports_cmd = app.add_subcommand("ports", "List serial ports (what --port auto sees)");
  ports_cmd->add_flag("--json", ports.json, "Print a JSON array");
  ports_cmd->callback([&] { rc = run_ports(ports); });

  // ---- section: synthesis --------------------------------------------------------------------
  SynthOptions synth;
  auto* synth_cmd = app.add_subcommand("synth", "Synthesize a wind field (Eqs. 10-12) as CSV");
  synth_cmd->add_option("--preset", synth.preset, "A paper case: Table 1 site + Table 3 fit")
      ->check(CLI::IsMember({"case1", "case2", "case3"}));
  synth_cmd->add_option("--params", synth.params, "Olesen A,B,alpha,beta,gamma (Eq. 9)");
  synth_cmd->add_option("--mean", synth.mean_ms, "Mean wind U at the sensor, m/s");
  synth_cmd->add_option("--sigma", synth.sigma_ms, "Target sigma_u, m/s (the measured one)");
  synth_cmd->add_option("--height", synth.height_m, "Sensor height z, m");
  synth_cmd->add_option("--roughness", synth.roughness_m, "Roughness length z0, m");
  synth_cmd->add_option("--points", synth.points, "Lateral points M")->capture_default_str();
  synth_cmd->add_option("--samples", synth.samples, "Samples per point N (even)")
      ->capture_default_str();
  synth_cmd->add_option("--dt", synth.dt_s, "Time step, s")->capture_default_str();
  synth_cmd->add_option("--seed", synth.seed, "Random seed")->capture_default_str();
  synth_cmd->add_option("--lowcut", synth.lowcut_hz, "Step 3 cut-off, Hz (with --measured)");
  synth_cmd->add_option("--measured", synth.measured, "CSV of the measured series (Step 3)");
  synth_cmd->add_option("--column", synth.column, "Column of --measured (default: speed_ms)");
  synth_cmd->add_option("--measured-dt", synth.measured_dt_s, "Step of --measured, s")
      ->capture_default_str();
  synth_cmd->add_option("--target-height", synth.target_height_m,
                        "Scale to this height with the power law (Eq. 1), m");
  synth_cmd->add_option("--spacing", synth.spacing_m, "Lateral point spacing, m")
      ->capture_default_str();
  synth_cmd
      ->add_option("--coherence", synth.coherence,
                   "Lateral coherence: davenport, iec or none (independent points)")
      ->capture_default_str();
  synth_cmd->add_option("--decay", synth.decay, "Davenport decay C_u,C_v (default 10,6.5)");
  synth_cmd->add_option("--lateral", synth.lateral, "line, or periodic (the points tile across y)")
      ->capture_default_str();
  synth_cmd->add_option("--out", synth.out, "Output CSV, or - for stdout")->required();
  synth_cmd->callback([&] { rc = run_synth(synth); });

  BoxCommandOptions box;
  auto* box_cmd =
      app.add_subcommand("box", "Write a turbulence box (u, v, w on a grid) for other tools");
  box_cmd->add_option("--grid", box.grid, "NYxNZ points (texture: NYxNX); default 31x31");
  box_cmd->add_option("--spacing", box.spacing, "DYxDZ or D, m; default 5");
  box_cmd->add_option("--hub-height", box.hub_height_m, "hub height Z, m; default 90");
  box_cmd->add_option("--duration", box.duration_s, "seconds; default 630");
  box_cmd->add_option("--dt", box.dt_s, "time step, s; default 0.05");
  box_cmd->add_option("--model", box.model, "iec-kaimal (or --session)");
  box_cmd->add_option("--class", box.iec_class, "IEC turbulence class A, B or C")
      ->capture_default_str();
  box_cmd->add_option("--uhub", box.hub_speed_ms, "hub-height mean speed, m/s; default 15");
  box_cmd->add_option("--session", box.session, "use this recorded session's fit");
  box_cmd->add_option("--fit", box.fit_id, "the fit id (default: the session's last)");
  add_db(box_cmd, box.db);
  box_cmd->add_option("--coherence", box.coherence, "u coherence: iec, davenport or none")
      ->capture_default_str();
  box_cmd->add_option("--coherence-vw", box.coherence_vw, "v and w: same (as u) or none")
      ->capture_default_str();
  box_cmd->add_option("--profile", box.profile, "mean profile: power or log")
      ->capture_default_str();
  box_cmd->add_option("--alpha", box.alpha, "power-law exponent (default 0.2; session: site's)");
  box_cmd->add_option("--roughness", box.roughness_m,
                      "log-law z0, m (default 0.03; session: site's)");
  box_cmd->add_option("--seed", box.seed, "random seed")->capture_default_str();
  box_cmd->add_flag("--constrain-low-band", box.constrain_low_band,
                    "the hub's u below the cut-off follows the recorded series");
  box_cmd->add_option("--cutoff", box.cutoff_hz, "low-band cut-off, Hz")->capture_default_str();
  box_cmd->add_option("--format", box.format, "bts, hawc2 or texture");
  box_cmd->add_option("--out", box.out, "output path (texture: a new directory)");
  box_cmd->add_option("--read", box.read, "print a .bts file's header and statistics");
  box_cmd->add_flag("--json", box.json, "with --read: JSON");
  box_cmd->callback([&] { rc = run_box(box); });

  // ---- section: stream client ----------------------------------------------------------------
  SubscribeOptions subscribe;
  auto* subscribe_cmd = app.add_subcommand("subscribe", "Print frames of windlogd's live stream");
  subscribe_cmd->add_option("url", subscribe.url, "ws://HOST:PORT/v1/stream")
      ->capture_default_str();
  subscribe_cmd->add_option("--grid", subscribe.grid, "grid NXxNY")->capture_default_str();
  subscribe_cmd->add_option("--spacing", subscribe.spacing_m, "cell spacing DX[xDY] in m")
      ->capture_default_str();
  subscribe_cmd->add_option("--rate", subscribe.rate_hz, "frames per second")
      ->capture_default_str();
  subscribe_cmd->add_option("--height", subscribe.height_m, "target height in m (default: sensor)");
  subscribe_cmd->add_option("--components", subscribe.components, "u, v or uv")
      ->capture_default_str();
  subscribe_cmd->add_option("--encoding", subscribe.encoding, "frame values: f32 or f16")
      ->check(CLI::IsMember({"f32", "f16"}))
      ->capture_default_str();
  subscribe_cmd->add_option("--count", subscribe.count, "exit after N frames (0: never)");
  subscribe_cmd->add_flag("--json", subscribe.json, "JSON lines instead of text");
  subscribe_cmd->add_flag("--events", subscribe.events, "also receive fit events");
  subscribe_cmd->add_option("--out", subscribe.out, "write the raw binary frames to FILE");
  subscribe_cmd->add_option("--token", subscribe.token, "subscriber token");
  subscribe_cmd->add_option("--timeout", subscribe.timeout_s, "seconds without a frame: fail")
      ->capture_default_str();
  subscribe_cmd->callback([&] { rc = run_subscribe(subscribe); });

  // ---- section: collect ----------------------------------------------------------------------
  CollectOptions collect;
  auto* collect_cmd = app.add_subcommand(
      "collect", "Archive every windlogd station heard on an MQTT broker into one database");
  collect_cmd->add_option("--broker", collect.broker, "mqtt://HOST[:PORT] or mqtts://HOST[:PORT]")
      ->required();
  add_db(collect_cmd, collect.db);
  collect_cmd
      ->add_option("--topics", collect.topics,
                   "MQTT filters; each .../sample one also subscribes .../state")
      ->capture_default_str();
  auto* collect_user = collect_cmd->add_option("--username", collect.username, "Broker login");
  collect_cmd
      ->add_option("--password-file", collect.password_file,
                   "File whose first line is the password")
      ->needs(collect_user);
  collect_cmd->add_option("--ca-file", collect.ca_file,
                          "mqtts: CA certificates (default: the system's)");
  collect_cmd->add_option("--qos", collect.qos, "0 or 1")
      ->check(CLI::IsMember({0, 1}))
      ->capture_default_str();
  collect_cmd->add_option("--client-id", collect.client_id,
                          "Client id of the persistent session (default windlog-collect-HOSTNAME)");
  collect_cmd
      ->add_option("--duration", collect.duration_s, "Stop after S seconds (0: at SIGINT/SIGTERM)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  collect_cmd->add_flag("--json", collect.json, "Print the summary as one JSON object");
  collect_cmd->callback([&] { rc = run_collect(collect); });

  // ---- end of sections -----------------------------------------------------------------------

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  }
  return rc;
}
