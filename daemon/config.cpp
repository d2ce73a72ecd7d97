#include "daemon/config.hpp"

#include <algorithm>
#include <boost/program_options.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "daemon/config_options.hpp"
#include "wind/paper_cases.hpp"
#include "wind/profile.hpp"

namespace windlog::daemon {
namespace {

namespace po = boost::program_options;

ConfigError invalid(std::string message) {
  return {ConfigErrorCode::kInvalid, std::move(message)};
}

bool is_loopback(const std::string& host) {
  return host == "::1" || host == "localhost" || host.rfind("127.", 0) == 0;
}

struct Alias {
  const char* flag;
  const char* key;
  std::string help;
};

std::vector<Alias> aliases() {
  const ListenOptions listen;
  return {
      {"port", "device.port", "serial device path, or auto"},
      {"db", "store.db", "database path"},
      {"listen", "server.listen",
       "ADDR:PORT to listen on (default " + listen.address + ":" + std::to_string(listen.port) +
           ")"},
      {"height", "site.height_m", "sensor height in m"},
      {"roughness", "site.roughness_m", "roughness length z0 in m"},
      {"terrain", "site.terrain", "terrain preset (city, suburban, open, sea)"},
      {"site", "site.name", "site name"},
      {"sample-clock", "device.sample_clock", "host | frames"},
  };
}

po::options_description file_description() {
  po::options_description d("Configuration (file keys, also usable as --section.key=value)");
  for (const auto& o : option_specs()) d.add_options()(o.key, po::value<std::string>(), o.help);
  return d;
}

po::options_description cli_description() {
  po::options_description d("windlogd options");
  const std::string config_help = std::string("config file (default ") + kDefaultConfigPath + ")";
  d.add_options()("help,h", "print this help")("version", "print the version")(
      "config", po::value<std::string>(), config_help.c_str())(
      "check-config", "validate the configuration (and the --replay file) and exit");
  d.add_options()("replay", po::value<std::string>(),
                  "read FILE instead of the serial port: a samples CSV if it ends in .csv, "
                  "else a capture (raw meter bytes)")(
      "speed", po::value<std::string>(),
      "replay speed: 1 real time (default), X times faster, 0 as fast as possible")(
      "replay-start", po::value<std::string>(),
      "replay clock origin, epoch ms or ISO-8601 UTC (default: start-up, whole second)")(
      "exit-at-end", "exit 0 once the replay has been stored (default: keep serving)");
  for (const auto& a : aliases()) {
    d.add_options()(a.flag, po::value<std::string>(), a.help.c_str());
  }
  d.add(file_description());
  return d;
}

// Merged lookup: alias flag, then dotted flag, then file.
class Source {
 public:
  Source(po::variables_map cli, po::variables_map file)
      : cli_(std::move(cli)), file_(std::move(file)), aliases_(aliases()) {}

  const po::variables_map& cli() const { return cli_; }

  std::optional<std::string> get(const std::string& key) const {
    for (const auto& a : aliases_) {
      if (key == a.key && cli_.count(a.flag)) return cli_[a.flag].as<std::string>();
    }
    if (cli_.count(key)) return cli_[key].as<std::string>();
    if (file_.count(key)) return file_[key].as<std::string>();
    return std::nullopt;
  }
  // Where a value comes from, for the roughness/terrain conflict rule: 2 alias/CLI, 1 file, 0 none.
  int level(const std::string& key) const {
    for (const auto& a : aliases_) {
      if (key == a.key && cli_.count(a.flag)) return 2;
    }
    if (cli_.count(key)) return 2;
    return file_.count(key) ? 1 : 0;
  }

 private:
  po::variables_map cli_, file_;
  std::vector<Alias> aliases_;
};

// The rules that join options, after each has been read: defaults that follow other options,
// the checks across options, and the site's values copied into the module options that use them.
Expected<void, ConfigError> resolve(const Source& src, bool terrain_read, Config& c) {
  SiteOptions& site = c.site;
  // Roughness: a terrain preset, or z0 directly (alpha then from the nearest preset).
  const wind::TerrainPreset preset = terrain_read
                                         ? *wind::terrain_by_name(site.terrain)
                                         : wind::terrain_nearest_roughness(site.roughness_m);
  site.terrain = std::string(preset.name);
  if (!src.get("site.alpha")) site.alpha = preset.alpha;
  if (site.roughness_m >= site.height_m) {
    return unexpected(
        invalid("site.roughness_m must be below site.height_m (log law needs z > z0)"));
  }
  const auto paper_case = wind::paper_case_by_name(c.model.default_model);
  if (paper_case && !src.get("model.default_speed_ms")) {
    c.model.default_speed_ms = paper_case->mean_speed_ms;
  }

  if (!is_loopback(c.listen.address) && !c.listen.allow_remote) {
    return unexpected(invalid("server.listen: " + c.listen.address +
                              " is not loopback; set server.allow_remote = true to expose it"));
  }
  protocol::Limits& l = c.server.limits;
  if (!src.get("server.max_rate_hz")) l.max_rate_hz = std::min(l.max_rate_hz, c.field.rate_hz);
  if (l.min_rate_hz > l.max_rate_hz) {
    return unexpected(invalid("server.min_rate_hz exceeds server.max_rate_hz"));
  }
  if (l.max_rate_hz > c.field.rate_hz) {
    return unexpected(invalid("server.max_rate_hz must not exceed field.rate_hz"));
  }

  if (c.field.decay_given && c.field.coherence.kind != wind::CoherenceKind::kDavenport) {
    return unexpected(invalid(
        "field.coherence_decay sets Davenport's C_u,C_v; it needs field.coherence = davenport"));
  }

  c.field.sensor_height_m = site.height_m;
  c.field.alpha = site.alpha;
  c.field.direction_deg = site.direction_deg;
  c.field.initial_speed_ms = c.model.default_speed_ms;
  c.server.default_height_m = site.height_m;
  c.fit.height_m = site.height_m;
  c.fit.roughness_m = site.roughness_m;
  auto prior = wind::make_prior(c.refit.spec, site.terrain);
  if (!prior) return unexpected(invalid("fit.prior: " + prior.error().message));
  c.fit.prior = *prior;
  if (auto ok = resolve_mqtt(c.mqtt, site.station); !ok) return unexpected(invalid(ok.error()));
  return {};
}

// --replay and its companions: command line only (a replay is a run, not a station's setup).
Expected<void, ConfigError> read_replay_flags(const po::variables_map& cli, ReplayOptions& r) {
  auto text = [&](const char* flag) {
    return cli.count(flag) ? std::optional(cli[flag].as<std::string>()) : std::nullopt;
  };
  if (auto path = text("replay")) {
    if (path->empty()) return unexpected(invalid("--replay: empty file name"));
    r.path = *path;
  }
  for (const char* flag : {"speed", "replay-start", "exit-at-end"}) {
    if (cli.count(flag) && !r.enabled()) {
      return unexpected(
          ConfigError{ConfigErrorCode::kUsage, std::string("--") + flag + " needs --replay FILE"});
    }
  }
  if (auto speed = text("speed")) {
    double v = 0;
    std::size_t used = 0;
    try {
      v = std::stod(*speed, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != speed->size() || !(v >= 0 && v <= kMaxReplaySpeed)) {
      return unexpected(invalid("--speed: \"" + *speed + "\" is not a number in [0, " +
                                std::to_string(static_cast<long long>(kMaxReplaySpeed)) +
                                "] (0: as fast as possible)"));
    }
    r.speed = v;
  }
  if (auto start = text("replay-start")) r.start = *start;
  r.exit_at_end = cli.count("exit-at-end") > 0;
  return {};
}

Expected<Config, ConfigError> build(const Source& src, std::string config_path,
                                    const std::string& default_web_root) {
  Config c;
  c.config_path = std::move(config_path);
  c.listen.web_root = default_web_root;
  // site.terrain and site.roughness_m both set z0: the one given at the higher level (command
  // line over file) is read and the other ignored; both at one level is ambiguous.
  const int terrain_level = src.level("site.terrain");
  const int rough_level = src.level("site.roughness_m");
  if (terrain_level > 0 && terrain_level == rough_level) {
    return unexpected(invalid("site.terrain and site.roughness_m both given; give one"));
  }
  const bool terrain_read = terrain_level > rough_level;
  const std::string_view ignored = terrain_read ? "site.roughness_m" : "site.terrain";
  for (const OptionSpec& o : option_specs()) {
    if (o.key == ignored) continue;
    if (const auto text = src.get(o.key)) WINDLOG_TRY(bind_option(o, *text, c));
  }
  WINDLOG_TRY(resolve(src, terrain_read, c));
  WINDLOG_TRY(read_replay_flags(src.cli(), c.device.replay));
  return c;
}

struct Parsed {
  po::variables_map cli;
  std::string config_path;
};

Expected<Parsed, ConfigError> parse_cli(const std::vector<std::string>& args) {
  Parsed p;
  // The Boost what() hang of percent_in_name() below, for flags: no option name contains '%'.
  for (const auto& a : args) {
    const std::string flag = a.substr(0, a.find('='));
    if (!flag.empty() && flag[0] == '-' && flag.find('%') != std::string::npos) {
      return unexpected(ConfigError{ConfigErrorCode::kUsage, flag + ": '%' in an option name"});
    }
  }
  try {
    po::store(po::command_line_parser(args).options(cli_description()).run(), p.cli);
  } catch (const po::error& e) {
    return unexpected(ConfigError{ConfigErrorCode::kUsage, e.what()});
  }
  if (p.cli.count("config")) {
    p.config_path = p.cli["config"].as<std::string>();
  } else if (std::filesystem::exists(kDefaultConfigPath)) {
    p.config_path = kDefaultConfigPath;
  }
  return p;
}

// Boost 1.74's error::what() replaces "%placeholder%"s in its message with the offending text
// and never returns when that text contains the placeholder itself, e.g. an unknown key
// "a%original_token%" (found by fuzz/fuzz_config).
// No section or option name contains '%', so such a line is refused before Boost sees it.
// (Boost strips comments from the first '#', as here.)
std::optional<std::string> percent_in_name(const std::string& text) {
  std::istringstream lines(text);
  std::string line;
  for (int n = 1; std::getline(lines, line); ++n) {
    const std::string_view content = std::string_view(line).substr(0, line.find('#'));
    if (content.substr(0, content.find('=')).find('%') != std::string_view::npos) {
      return "line " + std::to_string(n) + ": '%' in a section or option name";
    }
  }
  return std::nullopt;
}

// name labels the errors (the file's path).
Expected<po::variables_map, ConfigError> parse_text(const std::string& text,
                                                    const std::string& name) {
  po::variables_map vm;
  if (auto bad = percent_in_name(text)) {
    return unexpected(ConfigError{ConfigErrorCode::kFile, name + ": " + *bad});
  }
  std::istringstream in(text);
  try {
    po::store(po::parse_config_file(in, file_description(), /*allow_unregistered=*/false), vm);
  } catch (const po::error& e) {
    return unexpected(ConfigError{ConfigErrorCode::kFile, name + ": " + e.what()});
  }
  return vm;
}

Expected<po::variables_map, ConfigError> parse_file(const std::string& path) {
  if (path.empty()) return po::variables_map{};
  std::ifstream in(path);
  if (!in)
    return unexpected(ConfigError{ConfigErrorCode::kFile, "cannot read config file " + path});
  std::ostringstream text;
  text << in.rdbuf();
  return parse_text(text.str(), path);
}

}  // namespace

Expected<ListenAddress, ConfigError> parse_listen(const std::string& text) {
  ListenAddress out;
  std::string host, port;
  if (!text.empty() && text.front() == '[') {
    const auto close = text.find(']');
    if (close == std::string::npos || close + 1 >= text.size() || text[close + 1] != ':') {
      return unexpected(invalid("server.listen: \"" + text + "\" is not [ADDR]:PORT"));
    }
    host = text.substr(1, close - 1);
    port = text.substr(close + 2);
  } else {
    const auto colon = text.rfind(':');
    if (colon == std::string::npos || text.find(':') != colon) {
      return unexpected(invalid("server.listen: \"" + text + "\" is not ADDR:PORT"));
    }
    host = text.substr(0, colon);
    port = text.substr(colon + 1);
  }
  int port_number = -1;
  try {
    std::size_t used = 0;
    port_number = std::stoi(port, &used);
    if (used != port.size()) port_number = -1;
  } catch (const std::exception&) {
  }
  if (host.empty() || port_number < 0 || port_number > 65535) {
    return unexpected(
        invalid("server.listen: \"" + text + "\" needs an address and a port 0-65535"));
  }
  out.address = host;
  out.port = static_cast<std::uint16_t>(port_number);
  out.loopback = is_loopback(host);
  return out;
}

Expected<Invocation, ConfigError> parse_invocation(const std::vector<std::string>& args,
                                                   const std::string& default_web_root) {
  Invocation inv;
  inv.args = args;
  auto parsed = parse_cli(args);
  WINDLOG_TRY(parsed);
  if (parsed->cli.count("help")) {
    std::ostringstream help;
    help << "usage: windlogd [options]\n" << cli_description();
    inv.action = Action::kHelp;
    inv.help_text = help.str();
    return inv;
  }
  if (parsed->cli.count("version")) {
    inv.action = Action::kVersion;
    return inv;
  }
  if (parsed->cli.count("check-config")) inv.action = Action::kCheckConfig;
  auto config = reload_config(inv, default_web_root);
  WINDLOG_TRY(config);
  inv.config = std::move(*config);
  return inv;
}

Expected<Config, ConfigError> parse_config_text(std::string_view text,
                                                const std::string& default_web_root) {
  auto file = parse_text(std::string(text), "<config text>");
  WINDLOG_TRY(file);
  return build(Source(po::variables_map{}, std::move(*file)), "", default_web_root);
}

Expected<Config, ConfigError> reload_config(const Invocation& inv,
                                            const std::string& default_web_root) {
  auto parsed = parse_cli(inv.args);
  WINDLOG_TRY(parsed);
  auto file = parse_file(parsed->config_path);
  WINDLOG_TRY(file);
  return build(Source(parsed->cli, std::move(*file)), parsed->config_path, default_web_root);
}

}  // namespace windlog::daemon
