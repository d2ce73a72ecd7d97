#pragma once
// windlogd configuration: an INI file (boost::program_options, "[section]" + "key = value")
// overridden by command-line flags. Every option is documented in systemd/windlogd.conf. The
// same dotted names work on the command line (--server.max_clients=8), and the common ones have
// short aliases (--port, --db, --listen, --height, --roughness, --terrain, --site,
// --sample-clock). Precedence: alias flag > dotted flag > config file > built-in default.
// --replay FILE, --speed X, --replay-start T and --exit-at-end are command-line only and fill
// device.replay (daemon/replay_options.hpp); the file itself is read by load_replay().

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/expected.hpp"
#include "daemon/ingest_options.hpp"
#include "daemon/live_field_options.hpp"
#include "daemon/log.hpp"
#include "daemon/mqtt_options.hpp"
#include "daemon/server/server_options.hpp"
#include "store/store.hpp"
#include "wind/fit.hpp"
#include "wind/fit_prior.hpp"
#include "wind/refit_chain.hpp"

namespace windlog::daemon {

// [site]: where the sensor is. Parsing copies height, roughness, alpha and direction into the
// module options below that need them (fit, field, server).
struct SiteOptions {
  std::string station = "am4204";
  std::string name;
  double height_m = 3;  // sensor height z
  // The Table 2 preset the roughness and alpha come from: site.terrain, or else the preset
  // nearest to site.roughness_m.
  std::string terrain = "suburban";
  double roughness_m = 0.3;  // z0; suburban, the paper's Case 1
  double alpha = 0.22;       // power-law exponent for height scaling; the terrain's unless given
  double direction_deg = 0;
};

// [model]: the model before the first fit, and how often to refit.
struct ModelOptions {
  std::string default_model = "case1";  // case1..3 or kaimal
  int refit_every = 256;                // K: refit after this many new samples
  int window = 1024;                    // samples per fit window
  double crossfade_s = 10;
  // U before the first sample. Unless given, a paper case (case1..3) sets its own U.
  double default_speed_ms = 3;
};

// [fit]: the prior of the live refit and its sequential updating (docs/science.md, "The prior").
// Parsing builds wind::FitOptions::prior from spec and the site's terrain.
struct RefitOptions {
  wind::PriorSpec spec;  // fit.prior, fit.prior_centre, fit.prior_sd, fit.prior_peak_sd
  wind::SequentialOptions sequential;  // fit.sequential, fit.forgetting
};

// [store]: the database the daemon records into.
struct StoreOptions {
  std::string db_path = "/var/lib/windlogd/windlog.db";
  double flush_interval_s = 1;  // at most 1 s, so a crash loses at most ~1 s of samples
  // open.max_page_count caps the file in pages (PRAGMA max_page_count): a disk quota, and the
  // fault suite's "disk full" where no small filesystem can be mounted. 0: no cap. Live on
  // SIGHUP. The other open options keep the store's defaults.
  store::OpenOptions open;
};

// [server]: where to listen; the limits are in ServerOptions.
struct ListenOptions {
  std::string address = "127.0.0.1";
  std::uint16_t port = 8765;
  bool allow_remote = false;  // a non-loopback address is refused without it
  std::string web_root;       // static files; parsing fills in the caller's default
};

// The whole configuration, made of the option structs the modules take. Each default lives in
// the member initialisers of these structs; parsing applies the file and the command line.
struct Config {
  IngestOptions device;          // [device]
  StoreOptions store;            // [store]
  SiteOptions site;              // [site]
  ModelOptions model;            // [model]
  LiveFieldOptions field;        // [field]; plus the site's height, alpha, direction, model U
  ListenOptions listen;          // [server] listen, allow_remote, web_root
  server::ServerOptions server;  // [server] the rest; default_height_m is the site's
  RefitOptions refit;            // [fit]
  wind::FitOptions fit;          // the site's height and roughness, 1 Hz samples, the prior
  MqttOptions mqtt;              // [mqtt]
  log::Level log_level = log::Level::kInfo;  // [log]

  std::string config_path;  // the file read, or "" when none
};

// What the command line asked for besides running.
enum class Action { kRun, kCheckConfig, kHelp, kVersion };

struct Invocation {
  Action action = Action::kRun;
  Config config;
  std::string help_text;  // filled for kHelp
  // The raw command-line arguments, kept so SIGHUP can reload the file with the same overrides.
  std::vector<std::string> args;
};

enum class ConfigErrorCode { kUsage, kFile, kInvalid };
struct ConfigError {
  ConfigErrorCode code;
  std::string message;  // names the option and the problem
};

// The file used when --config is not given and it exists.
inline constexpr const char* kDefaultConfigPath = "/etc/windlogd/windlogd.conf";

// Parse args (without argv[0]) and the config file they name; validate everything.
// default_web_root fills server.web_root when the option is not set.
Expected<Invocation, ConfigError> parse_invocation(const std::vector<std::string>& args,
                                                   const std::string& default_web_root);

// The contents of a config file alone (no command line, no file system), validated as
// parse_invocation() validates them; config_path is "". For tests and fuzzing.
Expected<Config, ConfigError> parse_config_text(std::string_view text,
                                                const std::string& default_web_root);

// Re-read for SIGHUP: same arguments, fresh file contents.
Expected<Config, ConfigError> reload_config(const Invocation& inv,
                                            const std::string& default_web_root);

// Parse "ADDR:PORT", "[v6]:PORT"; also tells whether ADDR is loopback.
struct ListenAddress {
  std::string address;
  std::uint16_t port = 0;
  bool loopback = false;
};
Expected<ListenAddress, ConfigError> parse_listen(const std::string& text);

}  // namespace windlog::daemon
