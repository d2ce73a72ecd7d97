#include "daemon/config.hpp"

#include <boost/program_options.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "wind/paper_cases.hpp"
#include "wind/profile.hpp"

namespace windlog::daemon {
namespace {

namespace po = boost::program_options;

ConfigError invalid(std::string message) {
  return {ConfigErrorCode::kInvalid, std::move(message)};
}

// Every file option, as a string: conversion and range checks are ours, so every error names the
// option in the same words whether it came from the file or the command line.
const char* const kFileOptions[][2] = {
    {"device.port", "serial device path, or auto"},
    {"device.sample_clock", "host | frames"},
    {"device.silence_s", "seconds without a frame before a 'silent' event"},
    {"store.db", "SQLite database path"},
    {"store.flush_interval_s", "seconds between store flushes (<= 1)"},
    {"store.max_page_count", "cap of the database in pages, 0 for none"},
    {"site.station", "station name"},
    {"site.name", "site name"},
    {"site.height_m", "sensor height in m"},
    {"site.terrain", "city | suburban | open | sea"},
    {"site.roughness_m", "roughness length z0 in m"},
    {"site.alpha", "power-law exponent (default from terrain/roughness)"},
    {"site.direction_deg", "mean wind direction, degrees from north"},
    {"model.default", "case1 | case2 | case3 | kaimal"},
    {"model.refit_every", "refit after this many new samples"},
    {"model.window", "samples per fit window"},
    {"model.crossfade_s", "cross-fade time of a model swap in s"},
    {"model.default_speed_ms", "mean speed before the first sample (default: the preset's U)"},
    {"field.rate_hz", "field generator rate in Hz"},
    {"field.points", "independent lateral points"},
    {"field.lowcut_hz", "low-band cut-off in Hz"},
    {"field.spacing_m", "lateral distance between points in m"},
    {"field.history_s", "Taylor history in s"},
    {"field.seed", "random seed, 0 for the clock"},
    {"server.listen", "ADDR:PORT"},
    {"server.allow_remote", "allow a non-loopback listen address"},
    {"server.token", "subscriber/API token"},
    {"server.web_root", "static files directory"},
    {"server.max_connections", "open TCP connections"},
    {"server.max_clients", "WebSocket subscribers"},
    {"server.max_nx", "grid columns"},
    {"server.max_ny", "grid rows"},
    {"server.max_grid_cells", "nx * ny"},
    {"server.min_rate_hz", "lowest subscription rate"},
    {"server.max_rate_hz", "highest subscription rate"},
    {"server.max_message_bytes", "largest client message"},
    {"server.queue_frames", "frames queued per client"},
    {"server.send_buffer_frames", "kernel send buffer per client, in frames (0: autotuned)"},
    {"log.level", "error | warning | notice | info | debug"},
};

struct Alias {
  const char* flag;
  const char* key;
  const char* help;
};
const Alias kAliases[] = {
    {"port", "device.port", "serial device path, or auto"},
    {"db", "store.db", "database path"},
    {"listen", "server.listen", "ADDR:PORT to listen on (default 127.0.0.1:8765)"},
    {"height", "site.height_m", "sensor height in m"},
    {"roughness", "site.roughness_m", "roughness length z0 in m"},
    {"terrain", "site.terrain", "terrain preset (city, suburban, open, sea)"},
    {"site", "site.name", "site name"},
    {"sample-clock", "device.sample_clock", "host | frames"},
};

po::options_description file_description() {
  po::options_description d("Configuration (file keys, also usable as --section.key=value)");
  for (const auto& o : kFileOptions) d.add_options()(o[0], po::value<std::string>(), o[1]);
  return d;
}

po::options_description cli_description() {
  po::options_description d("windlogd options");
  d.add_options()("help,h", "print this help")("version", "print the version")(
      "config", po::value<std::string>(), "config file (default /etc/windlogd/windlogd.conf)")(
      "check-config", "validate the configuration and exit");
  for (const auto& a : kAliases) d.add_options()(a.flag, po::value<std::string>(), a.help);
  d.add(file_description());
  return d;
}

// Merged lookup: alias flag, then dotted flag, then file.
class Source {
 public:
  Source(po::variables_map cli, po::variables_map file)
      : cli_(std::move(cli)), file_(std::move(file)) {}

  std::optional<std::string> get(const std::string& key) const {
    for (const auto& a : kAliases) {
      if (key == a.key && cli_.count(a.flag)) return cli_[a.flag].as<std::string>();
    }
    if (cli_.count(key)) return cli_[key].as<std::string>();
    if (file_.count(key)) return file_[key].as<std::string>();
    return std::nullopt;
  }
  // Where a value comes from, for the roughness/terrain conflict rule: 2 alias/CLI, 1 file, 0 none.
  int level(const std::string& key) const {
    for (const auto& a : kAliases) {
      if (key == a.key && cli_.count(a.flag)) return 2;
    }
    if (cli_.count(key)) return 2;
    return file_.count(key) ? 1 : 0;
  }

 private:
  po::variables_map cli_, file_;
};

Expected<double, ConfigError> to_number(const std::string& key, const std::string& text) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  return unexpected(invalid(key + ": \"" + text + "\" is not a number"));
}

// Read key into out when set, checking lo <= value <= hi.
template <class T>
Expected<void, ConfigError> read_number(const Source& src, const std::string& key, T& out,
                                        double lo, double hi) {
  const auto text = src.get(key);
  if (!text) return {};
  auto v = to_number(key, *text);
  if (!v) return unexpected(v.error());
  if (*v < lo || *v > hi) {
    std::ostringstream msg;
    msg << key << ": " << *v << " is outside [" << lo << ", " << hi << "]";
    return unexpected(invalid(msg.str()));
  }
  if constexpr (std::is_integral_v<T>) {
    if (std::floor(*v) != *v) return unexpected(invalid(key + ": must be an integer"));
  }
  out = static_cast<T>(*v);
  return {};
}

Expected<void, ConfigError> read_bool(const Source& src, const std::string& key, bool& out) {
  const auto text = src.get(key);
  if (!text) return {};
  if (*text == "true" || *text == "yes" || *text == "1" || *text == "on") {
    out = true;
  } else if (*text == "false" || *text == "no" || *text == "0" || *text == "off") {
    out = false;
  } else {
    return unexpected(invalid(key + ": \"" + *text + "\" is not a boolean (true/false)"));
  }
  return {};
}

#define WINDLOG_TRY(expr)                   \
  do {                                      \
    auto r_ = (expr);                       \
    if (!r_) return unexpected(r_.error()); \
  } while (0)

Expected<Config, ConfigError> build(const Source& src, std::string config_path,
                                    const std::string& default_web_root) {
  Config c;
  c.config_path = std::move(config_path);
  if (auto v = src.get("device.port")) c.port = *v;
  if (c.port.empty()) return unexpected(invalid("device.port: empty (use a path or auto)"));
  if (auto v = src.get("device.sample_clock")) {
    if (*v == "host") {
      c.sample_clock = SampleClock::kHost;
    } else if (*v == "frames") {
      c.sample_clock = SampleClock::kFrames;
    } else {
      return unexpected(invalid("device.sample_clock: \"" + *v + "\" is not host or frames"));
    }
  }
  WINDLOG_TRY(read_number(src, "device.silence_s", c.silence_s, 0.5, 3600));
  if (auto v = src.get("store.db")) c.db_path = *v;
  if (c.db_path.empty()) return unexpected(invalid("store.db: empty"));
  WINDLOG_TRY(read_number(src, "store.flush_interval_s", c.flush_interval_s, 0.01, 1.0));
  WINDLOG_TRY(read_number(src, "store.max_page_count", c.max_page_count, 0, 4294967294.0));

  if (auto v = src.get("site.station")) c.station = *v;
  if (auto v = src.get("site.name")) c.site = *v;
  WINDLOG_TRY(read_number(src, "site.height_m", c.height_m, 0.05, 200));
  WINDLOG_TRY(read_number(src, "site.direction_deg", c.direction_deg, 0, 360));

  // Roughness: a terrain preset, or z0 directly (alpha then from the nearest preset). The same
  // level naming both is ambiguous; a command-line value beats the file's other one.
  const int terrain_level = src.level("site.terrain");
  const int rough_level = src.level("site.roughness_m");
  if (terrain_level > 0 && terrain_level == rough_level) {
    return unexpected(invalid("site.terrain and site.roughness_m both given; give one"));
  }
  if (terrain_level > rough_level) {
    const auto name = *src.get("site.terrain");
    const auto preset = wind::terrain_by_name(name);
    if (!preset) {
      return unexpected(
          invalid("site.terrain: \"" + name + "\" is not city, suburban, open or sea"));
    }
    c.terrain = std::string(preset->name);
    c.roughness_m = preset->roughness_m;
    c.alpha = preset->alpha;
  } else {
    c.roughness_m = 0.3;  // suburban, the paper's Case 1
    WINDLOG_TRY(read_number(src, "site.roughness_m", c.roughness_m, 1e-5, 10));
    const auto nearest = wind::terrain_nearest_roughness(c.roughness_m);
    c.terrain = std::string(nearest.name);
    c.alpha = nearest.alpha;
  }
  WINDLOG_TRY(read_number(src, "site.alpha", c.alpha, 0.01, 1.0));
  if (c.roughness_m >= c.height_m) {
    return unexpected(
        invalid("site.roughness_m must be below site.height_m (log law needs z > z0)"));
  }

  if (auto v = src.get("model.default")) c.default_model = *v;
  if (c.default_model != "kaimal" && !wind::paper_case_by_name(c.default_model)) {
    return unexpected(
        invalid("model.default: \"" + c.default_model + "\" is not case1, case2, case3 or kaimal"));
  }
  WINDLOG_TRY(read_number(src, "model.refit_every", c.refit_every, 1, 1 << 20));
  WINDLOG_TRY(read_number(src, "model.window", c.window, 64, 1 << 20));
  WINDLOG_TRY(read_number(src, "model.crossfade_s", c.crossfade_s, 0, 3600));
  if (const auto preset = wind::paper_case_by_name(c.default_model)) {
    c.default_speed_ms = preset->mean_speed_ms;
  }
  WINDLOG_TRY(read_number(src, "model.default_speed_ms", c.default_speed_ms, 0.1, 100));

  WINDLOG_TRY(read_number(src, "field.rate_hz", c.field_rate_hz, 1, 240));
  WINDLOG_TRY(read_number(src, "field.points", c.field_points, 1, 1024));
  WINDLOG_TRY(read_number(src, "field.lowcut_hz", c.lowcut_hz, 0.001, 0.45));
  WINDLOG_TRY(read_number(src, "field.spacing_m", c.field_spacing_m, 0.01, 100));
  WINDLOG_TRY(read_number(src, "field.history_s", c.history_s, 1, 600));
  WINDLOG_TRY(read_number(src, "field.seed", c.seed, 0, 9.0e15));

  bool loopback = true;  // the default 127.0.0.1
  if (auto v = src.get("server.listen")) {
    auto listen = parse_listen(*v);
    if (!listen) return unexpected(listen.error());
    c.listen_address = listen->address;
    c.listen_port = listen->port;
    loopback = listen->loopback;
  }
  WINDLOG_TRY(read_bool(src, "server.allow_remote", c.allow_remote));
  if (!loopback && !c.allow_remote) {
    return unexpected(invalid("server.listen: " + c.listen_address +
                              " is not loopback; set server.allow_remote = true to expose it"));
  }
  if (auto v = src.get("server.token")) c.token = *v;
  c.web_root = default_web_root;
  if (auto v = src.get("server.web_root")) c.web_root = *v;
  WINDLOG_TRY(read_number(src, "server.max_connections", c.max_connections, 1, 100000));
  protocol::Limits& l = c.limits;
  WINDLOG_TRY(read_number(src, "server.max_clients", l.max_clients, 1, 100000));
  WINDLOG_TRY(read_number(src, "server.max_nx", l.max_nx, 1, 4096));
  WINDLOG_TRY(read_number(src, "server.max_ny", l.max_ny, 1, 4096));
  WINDLOG_TRY(read_number(src, "server.max_grid_cells", l.max_grid_cells, 1, 1 << 22));
  WINDLOG_TRY(read_number(src, "server.min_rate_hz", l.min_rate_hz, 0.1, 240));
  l.max_rate_hz = std::min(l.max_rate_hz, c.field_rate_hz);
  WINDLOG_TRY(read_number(src, "server.max_rate_hz", l.max_rate_hz, 0.1, 240));
  if (l.min_rate_hz > l.max_rate_hz) {
    return unexpected(invalid("server.min_rate_hz exceeds server.max_rate_hz"));
  }
  if (l.max_rate_hz > c.field_rate_hz) {
    return unexpected(invalid("server.max_rate_hz must not exceed field.rate_hz"));
  }
  WINDLOG_TRY(read_number(src, "server.max_message_bytes", l.max_message_bytes, 64, 65536));
  WINDLOG_TRY(read_number(src, "server.queue_frames", l.queue_frames, 1, 1024));
  WINDLOG_TRY(read_number(src, "server.send_buffer_frames", c.send_buffer_frames, 0, 1024));

  if (auto v = src.get("log.level")) {
    if (!log::parse_level(*v, c.log_level)) {
      return unexpected(
          invalid("log.level: \"" + *v + "\" is not error, warning, notice, info or debug"));
    }
  }
  return c;
}

struct Parsed {
  po::variables_map cli;
  std::string config_path;
  bool explicit_config = false;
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
    p.explicit_config = true;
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
  out.loopback = host == "::1" || host == "localhost" || host.rfind("127.", 0) == 0;
  return out;
}

Expected<Invocation, ConfigError> parse_invocation(const std::vector<std::string>& args,
                                                   const std::string& default_web_root) {
  Invocation inv;
  inv.args = args;
  auto parsed = parse_cli(args);
  if (!parsed) return unexpected(parsed.error());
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
  if (!config) return unexpected(config.error());
  inv.config = std::move(*config);
  return inv;
}

Expected<Config, ConfigError> parse_config_text(std::string_view text,
                                                const std::string& default_web_root) {
  auto file = parse_text(std::string(text), "<config text>");
  if (!file) return unexpected(file.error());
  return build(Source(po::variables_map{}, std::move(*file)), "", default_web_root);
}

Expected<Config, ConfigError> reload_config(const Invocation& inv,
                                            const std::string& default_web_root) {
  auto parsed = parse_cli(inv.args);
  if (!parsed) return unexpected(parsed.error());
  auto file = parse_file(parsed->config_path);
  if (!file) return unexpected(file.error());
  return build(Source(parsed->cli, std::move(*file)), parsed->config_path, default_web_root);
}

}  // namespace windlog::daemon
