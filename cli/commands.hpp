#pragma once
// The windlog subcommands, one run_* function each, implemented in cmd_<name>.cpp. main.cpp (the
// only file that includes CLI11) fills these plain option structs and calls them. Each returns
// the process exit code: 0 ok, 1 runtime failure (message on stderr), 2 bad usage or input.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cli/prior_options.hpp"

namespace windlog::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

// ---- section: science ------------------------------------------------------------------------
struct PaperOptions {
  bool json = false;
};
int run_paper(const PaperOptions& opt);

// windlog fit: one Olesen fit of a CSV series (cli/cmd_fit.cpp, docs/science.md).
struct FitCommandOptions {
  std::string csv_path;
  std::optional<std::string> column;  // default: speed_ms, else the first numeric column
  double dt_s = 1.0;
  double height_m = 3.0;
  double roughness_m = 0.3;
  std::string mode = "free";  // free | paper
  bool integral = false;      // add the in-band variance residual (IV)
  int bins_per_decade = 10;
  bool hann = false;
  std::string detrend = "mean";  // mean | linear
  // The prior's preset comes from this Table 2 terrain; default: the one nearest the roughness.
  std::optional<std::string> terrain;
  PriorFlags prior;  // the default (preset) prior; --prior none: the free fit of before
  bool json = false;
};
int run_fit(const FitCommandOptions& opt);

// windlog validate: out-of-sample scores of the spectrum predictors over a session or a CSV
// series (cli/cmd_validate.cpp, wind/validate.hpp).
struct ValidateCommandOptions {
  std::string db;
  std::optional<std::int64_t> session;  // SESSION, or else csv_path
  std::string csv_path;
  std::optional<std::string> column;   // --csv only
  std::optional<double> dt_s;          // --csv only; default 1
  std::optional<double> height_m;      // --csv only (required there)
  std::optional<double> roughness_m;   // --csv only (required there)
  std::optional<std::string> terrain;  // default: the session's, else nearest the roughness
  std::int64_t window = 1024;
  std::int64_t step = 1024;
  PriorFlags prior;
  bool json = false;
};
int run_validate(const ValidateCommandOptions& opt);

// windlog box: a turbulence box for other tools (cli/cmd_box.cpp, docs/boxes.md). Unset
// geometry takes the format's defaults (docs/boxes.md).
struct BoxCommandOptions {
  std::string db;
  std::optional<std::string> grid;     // "NYxNZ" (texture: "NYxNX")
  std::optional<std::string> spacing;  // "DYxDZ" or "D", m
  std::optional<double> hub_height_m;
  std::optional<double> duration_s;
  std::optional<double> dt_s;
  std::string model;                    // "iec-kaimal", or empty with --session
  std::string iec_class = "B";          // A | B | C
  std::optional<double> hub_speed_ms;   // iec-kaimal: default 15 m/s
  std::optional<std::int64_t> session;  // the session's fit instead of --model
  std::optional<std::int64_t> fit_id;   // default: the session's last fit
  std::string coherence = "iec";        // u: iec | davenport | none
  std::string coherence_vw = "same";    // v and w: same (as u) | none (TurbSim's IECKAI)
  std::string profile = "power";        // power | log
  std::optional<double> alpha;          // power law exponent (default 0.2, session: the site's)
  std::optional<double> roughness_m;    // log law z0 (default 0.03, session: the site's)
  std::uint64_t seed = 1;
  bool constrain_low_band = false;  // --session only
  double cutoff_hz = 0.01;          // the low band's cut-off
  std::string format;               // bts | hawc2 | texture
  std::string out;
  std::optional<std::string> read;  // --read FILE.bts: print its header and statistics
  bool json = false;
};
int run_box(const BoxCommandOptions& opt);

// ---- section: store --------------------------------------------------------------------------
// The recorded-sessions subcommands (docs/cli.md). db is --db, else $WINDLOG_DB, else
// kDefaultDbPath. Listings print a table, or JSON with --json.
inline constexpr const char* kDefaultDbPath = "/var/lib/windlogd/windlog.db";
std::string default_db_path();  // $WINDLOG_DB if set and non-empty, else kDefaultDbPath

struct SessionsOptions {
  std::string db;
  bool json = false;
};
int run_sessions(const SessionsOptions& opt);

struct StatsOptions {
  std::string db;
  std::int64_t session = 0;
  std::int64_t window = 1024;  // samples per window
  bool json = false;
};
int run_stats(const StatsOptions& opt);

struct FitsOptions {
  std::string db;
  std::int64_t session = 0;
  bool json = false;
};
int run_fits(const FitsOptions& opt);

struct EventsOptions {
  std::string db;
  std::int64_t session = 0;
  bool json = false;
};
int run_events(const EventsOptions& opt);

struct ExportOptions {
  std::string db;
  std::int64_t session = 0;
  std::string from, to;        // epoch ms or ISO-8601 UTC; empty: unbounded
  std::string format = "csv";  // csv | json
};
int run_export(const ExportOptions& opt);

struct ImportOptions {
  std::string db;
  std::string file;
  std::string site;
  double height_m = 0;
  double roughness_m = 0;
  double dt_s = 1.0;
  std::string terrain;
  std::string start;   // origin of t_s / --dt rows; empty: now
  bool refit = false;  // then refit the new session (run_refit's defaults, these prior flags)
  PriorFlags prior;
  bool json = false;
};
int run_import(const ImportOptions& opt);

// windlog refit: recompute a recorded session's fits as the daemon makes them
// (cli/cmd_refit.cpp).
struct RefitCommandOptions {
  std::string db;
  std::int64_t session = 0;
  std::int64_t window = 1024;  // samples per fit window (model.window)
  std::int64_t every = 256;    // a fit after this many new samples (model.refit_every)
  bool replace = false;        // delete the session's old fits (else: refuse if it has some)
  PriorFlags prior;
  bool json = false;
};
int run_refit(const RefitCommandOptions& opt);

// ---- section: meter --------------------------------------------------------------------------
struct MonitorOptions {
  std::string port;        // a tty path, or "auto"
  std::string replay;      // instead of --port: decode a capture file
  std::string vid_pid;     // --port auto: comma-separated VID:PID list; empty: the defaults
  std::int64_t count = 0;  // exit after this many lines (readings or samples); 0: never
  double timeout_s = 0;    // give up (exit 1) after this long; 0: never
  bool json = false;
  bool samples = false;               // print the reducer's 1 Hz samples instead of readings
  std::string sample_clock = "host";  // with --samples: host | frames
};
int run_monitor(const MonitorOptions& opt);

struct PortsOptions {
  bool json = false;
};
int run_ports(const PortsOptions& opt);

// ---- section: synthesis ----------------------------------------------------------------------
// windlog synth: a field of M points x N samples of u (with the mean) and v, as CSV
// (cli/cmd_synth.cpp, docs/synthesis.md).
struct SynthOptions {
  std::string preset;                 // case1 | case2 | case3; empty: --params
  std::string params;                 // "A,B,alpha,beta,gamma" (Eq. 9)
  std::optional<double> mean_ms;      // U at the sensor height (required with --params)
  std::optional<double> sigma_ms;     // target sigma_u (required with --params)
  std::optional<double> height_m;     // z (required with --params)
  std::optional<double> roughness_m;  // z0 (required with --params)
  std::int64_t points = 1;
  std::int64_t samples = 1024;
  double dt_s = 1.0;
  std::uint64_t seed = 1;
  std::optional<double> lowcut_hz;  // Step 3, with --measured
  std::string measured;             // CSV of the measured series
  std::optional<std::string> column;
  double measured_dt_s = 1.0;
  std::optional<double> target_height_m;  // power-law scaling (Eq. 1)
  double spacing_m = 1.0;                 // lateral spacing of the points
  std::string coherence = "davenport";    // davenport | iec | none
  std::optional<std::string> decay;       // "C_u,C_v" (Davenport)
  std::string lateral = "line";           // line | periodic
  std::string out;                        // CSV path, or "-" for stdout
};
int run_synth(const SynthOptions& opt);

// ---- section: stream client ------------------------------------------------------------------
struct SubscribeOptions {
  std::string url = "ws://127.0.0.1:8765/v1/stream";
  std::string grid = "16x16";     // NXxNY
  std::string spacing_m = "0.5";  // DX[xDY], metres
  double rate_hz = 30;
  std::optional<double> height_m;  // default: the sensor height
  std::string components = "uv";   // any of u, v
  std::string encoding = "f32";    // frame values: f32 or f16 (docs/protocol.md section 4)
  long count = 0;                  // frames, then exit; 0: until interrupted
  bool json = false;               // JSON lines (frames summarised, server messages verbatim)
  bool events = false;             // also subscribe to the fits channel
  std::string out;                 // append raw frames (docs/protocol.md section 4) here
  std::string token;
  double timeout_s = 10;  // give up when no frame arrives for this long
};
int run_subscribe(const SubscribeOptions& opt);

// ---- section: collect ------------------------------------------------------------------------
// windlog collect: archive every windlogd station heard on an MQTT broker into one database
// (cli/cmd_collect.cpp, rules in cli/collect_archive.hpp, docs/cli.md). A writer of db, like the
// daemon. For each filter ending in "/sample" the same filter ending in "/state" is subscribed
// too (first), for the retained site metadata. The session on the broker is persistent
// (clean_session false, client_id fixed), so that it keeps QoS 1 samples while collect is away.
struct CollectOptions {
  std::string broker;  // mqtt://HOST[:PORT] | mqtts://HOST[:PORT]
  std::string db;
  std::vector<std::string> topics{"windlog/+/sample"};  // MQTT filters
  std::string username;                                 // empty: none
  std::string password_file;             // its first line is the password; needs username
  std::string ca_file;                   // mqtts only; empty: the system's CA certificates
  int qos = 1;                           // 0 | 1
  std::optional<std::string> client_id;  // default: "windlog-collect-<hostname>"
  double duration_s = 0;                 // stop after this long; 0: at SIGINT or SIGTERM
  bool json = false;                     // the summary as one JSON object
};
int run_collect(const CollectOptions& opt);

// ---- end of sections -------------------------------------------------------------------------

}  // namespace windlog::cli
