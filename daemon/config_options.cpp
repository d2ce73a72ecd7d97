#include "daemon/config_options.hpp"

#include <cmath>
#include <sstream>
#include <type_traits>

#include "drivers/lutron/reducer.hpp"
#include "wind/coherence.hpp"
#include "wind/paper_cases.hpp"
#include "wind/profile.hpp"

namespace windlog::daemon {
namespace {

ConfigError invalid(std::string message) {
  return {ConfigErrorCode::kInvalid, std::move(message)};
}

// The member binding of c.path.
// clang-format off
#define WINDLOG_MEMBER(path) ([](Config& c) -> auto& { return c.path; })
// clang-format on

Expected<void, ConfigError> not_empty(const std::string& key, const std::string& text,
                                      std::string& out, const char* hint) {
  if (text.empty()) return unexpected(invalid(key + ": empty" + hint));
  out = text;
  return {};
}

Expected<void, ConfigError> parse_port(const std::string& key, const std::string& text, Config& c) {
  return not_empty(key, text, c.device.port, " (use a path or auto)");
}

Expected<void, ConfigError> parse_db(const std::string& key, const std::string& text, Config& c) {
  return not_empty(key, text, c.store.db_path, "");
}

Expected<void, ConfigError> parse_clock(const std::string& key, const std::string& text,
                                        Config& c) {
  const auto clock = lutron::parse_sample_clock(text);
  if (!clock) return unexpected(invalid(key + ": \"" + text + "\" is not host or frames"));
  c.device.clock = *clock;
  return {};
}

// The preset's roughness; its alpha unless site.alpha is given (resolve()).
Expected<void, ConfigError> parse_terrain(const std::string& key, const std::string& text,
                                          Config& c) {
  const auto preset = wind::terrain_by_name(text);
  if (!preset) {
    return unexpected(invalid(key + ": \"" + text + "\" is not city, suburban, open or sea"));
  }
  c.site.terrain = std::string(preset->name);
  c.site.roughness_m = preset->roughness_m;
  return {};
}

Expected<void, ConfigError> parse_model(const std::string& key, const std::string& text,
                                        Config& c) {
  if (text != "kaimal" && !wind::paper_case_by_name(text)) {
    return unexpected(invalid(key + ": \"" + text + "\" is not case1, case2, case3 or kaimal"));
  }
  c.model.default_model = text;
  return {};
}

Expected<void, ConfigError> parse_prior(const std::string& key, const std::string& text,
                                        Config& c) {
  if (text != "preset" && text != "none" && !wind::prior_preset_params(text, "")) {
    return unexpected(
        invalid(key + ": \"" + text + "\" is not preset, kaimal, case1, case2, case3 or none"));
  }
  c.refit.spec.preset = text;
  return {};
}

Expected<void, ConfigError> parse_prior_centre(const std::string& key, const std::string& text,
                                               Config& c) {
  auto centre = wind::parse_prior_centre(text);
  if (!centre) return unexpected(invalid(key + ": " + centre.error().message));
  c.refit.spec.centre = *centre;
  return {};
}

Expected<void, ConfigError> parse_listen_option(const std::string&, const std::string& text,
                                                Config& c) {
  auto listen = parse_listen(text);
  WINDLOG_TRY(listen);
  c.listen.address = listen->address;
  c.listen.port = listen->port;
  return {};
}

Expected<void, ConfigError> parse_log_level(const std::string& key, const std::string& text,
                                            Config& c) {
  if (!log::parse_level(text, c.log_level)) {
    return unexpected(
        invalid(key + ": \"" + text + "\" is not error, warning, notice, info or debug"));
  }
  return {};
}

Expected<void, ConfigError> parse_coherence(const std::string& key, const std::string& text,
                                            Config& c) {
  auto kind = wind::parse_coherence_kind(text);
  if (!kind) return unexpected(invalid(key + ": " + kind.error().message));
  c.field.coherence.kind = *kind;
  return {};
}

Expected<void, ConfigError> parse_coherence_decay(const std::string& key, const std::string& text,
                                                  Config& c) {
  if (auto ok = wind::parse_coherence_decay(text, c.field.coherence); !ok)
    return unexpected(invalid(key + ": " + ok.error().message));
  c.field.decay_given = true;
  return {};
}

Expected<void, ConfigError> parse_lateral(const std::string& key, const std::string& text,
                                          Config& c) {
  auto domain = wind::parse_lateral_domain(text);
  if (!domain) return unexpected(invalid(key + ": " + domain.error().message));
  c.field.lateral = *domain;
  return {};
}

const OptionSpec kOptions[] = {
    {"device.port", "serial device path, or auto", parse_port},
    {"device.sample_clock", "host | frames", parse_clock},
    {"device.silence_s", "seconds without a frame before a 'silent' event",
     WINDLOG_MEMBER(device.silence_s), 0.5, 3600},
    {"store.db", "SQLite database path", parse_db},
    {"store.flush_interval_s", "seconds between store flushes (<= 1)",
     WINDLOG_MEMBER(store.flush_interval_s), 0.01, 1.0},
    {"store.max_page_count", "cap of the database in pages, 0 for none",
     WINDLOG_MEMBER(store.open.max_page_count), 0, 4294967294.0},
    {"site.station", "station name", WINDLOG_MEMBER(site.station)},
    {"site.name", "site name", WINDLOG_MEMBER(site.name)},
    {"site.height_m", "sensor height in m", WINDLOG_MEMBER(site.height_m), 0.05, 200},
    {"site.terrain", "city | suburban | open | sea", parse_terrain},
    {"site.roughness_m", "roughness length z0 in m", WINDLOG_MEMBER(site.roughness_m), 1e-5, 10},
    {"site.alpha", "power-law exponent (default from terrain/roughness)",
     WINDLOG_MEMBER(site.alpha), 0.01, 1.0},
    {"site.direction_deg", "mean wind direction, degrees from north",
     WINDLOG_MEMBER(site.direction_deg), 0, 360},
    {"model.default", "case1 | case2 | case3 | kaimal", parse_model},
    {"model.refit_every", "refit after this many new samples", WINDLOG_MEMBER(model.refit_every), 1,
     1 << 20},
    {"model.window", "samples per fit window", WINDLOG_MEMBER(model.window), 64, 1 << 20},
    {"model.crossfade_s", "cross-fade time of a model swap in s", WINDLOG_MEMBER(model.crossfade_s),
     0, 3600},
    {"model.default_speed_ms", "mean speed before the first sample (default: the preset's U)",
     WINDLOG_MEMBER(model.default_speed_ms), 0.1, 100},
    {"fit.prior", "preset | kaimal | case1 | case2 | case3 | none (preset: the terrain's)",
     parse_prior},
    {"fit.prior_centre", "ALPHA,GAMMA: the prior's centre instead of the preset's",
     parse_prior_centre},
    {"fit.prior_sd", "sd of ln alpha and ln gamma in the prior",
     WINDLOG_MEMBER(refit.spec.shape_sd_ln), 1e-6, 100},
    {"fit.prior_peak_sd", "sd of ln f_m and ln G_m around the preset's peak, 0 for none",
     WINDLOG_MEMBER(refit.spec.peak_sd_ln), 0, 100},
    {"fit.sequential", "carry each fit's posterior to the next window's prior",
     WINDLOG_MEMBER(refit.sequential.enabled)},
    {"fit.forgetting", "share of a window's information kept into the next (0, 1]",
     WINDLOG_MEMBER(refit.sequential.forgetting), 1e-6, 1},
    {"field.rate_hz", "field generator rate in Hz", WINDLOG_MEMBER(field.rate_hz), 1, 240},
    {"field.points", "lateral points", WINDLOG_MEMBER(field.points), 1, 1024},
    {"field.coherence", "lateral coherence: davenport | iec | none", parse_coherence},
    {"field.coherence_decay", "Davenport decay C_u,C_v (default 10,6.5)", parse_coherence_decay},
    {"field.lateral", "line | periodic (the field tiles across y)", parse_lateral},
    {"field.lowcut_hz", "low-band cut-off in Hz", WINDLOG_MEMBER(field.lowcut_hz), 0.001, 0.45},
    {"field.spacing_m", "lateral distance between points in m", WINDLOG_MEMBER(field.spacing_m),
     0.01, 100},
    {"field.history_s", "Taylor history in s", WINDLOG_MEMBER(field.history_s), 1, 600},
    {"field.seed", "random seed, 0 for the clock", WINDLOG_MEMBER(field.seed), 0, 9.0e15},
    {"server.listen", "ADDR:PORT", parse_listen_option},
    {"server.allow_remote", "allow a non-loopback listen address",
     WINDLOG_MEMBER(listen.allow_remote)},
    {"server.token", "subscriber/API token", WINDLOG_MEMBER(server.token)},
    {"server.web_root", "static files directory", WINDLOG_MEMBER(listen.web_root)},
    {"server.max_connections", "open TCP connections", WINDLOG_MEMBER(server.max_connections), 1,
     100000},
    {"server.max_clients", "open /v1/stream WebSocket connections, idle ones included",
     WINDLOG_MEMBER(server.limits.max_clients), 1, 100000},
    {"server.max_nx", "grid columns", WINDLOG_MEMBER(server.limits.max_nx), 1, 4096},
    {"server.max_ny", "grid rows", WINDLOG_MEMBER(server.limits.max_ny), 1, 4096},
    {"server.max_grid_cells", "nx * ny", WINDLOG_MEMBER(server.limits.max_grid_cells), 1, 1 << 22},
    {"server.min_rate_hz", "lowest subscription rate", WINDLOG_MEMBER(server.limits.min_rate_hz),
     0.1, 240},
    {"server.max_rate_hz", "highest subscription rate", WINDLOG_MEMBER(server.limits.max_rate_hz),
     0.1, 240},
    {"server.max_message_bytes", "largest client message",
     WINDLOG_MEMBER(server.limits.max_message_bytes), 64, 65536},
    {"server.queue_frames", "frames queued per client", WINDLOG_MEMBER(server.limits.queue_frames),
     1, 1024},
    {"server.send_buffer_frames", "kernel send buffer per client, in frames (0: autotuned)",
     WINDLOG_MEMBER(server.send_buffer_frames), 0, 1024},
    {"mqtt.url", "broker, mqtt://HOST[:PORT] or mqtts://HOST[:PORT]; empty: no MQTT",
     WINDLOG_MEMBER(mqtt.url)},
    {"mqtt.username", "broker user name", WINDLOG_MEMBER(mqtt.client.username)},
    {"mqtt.password_file", "file whose first line is the password",
     WINDLOG_MEMBER(mqtt.password_file)},
    {"mqtt.ca_file", "mqtts: CA certificates (default: the system's)",
     WINDLOG_MEMBER(mqtt.client.ca_file)},
    {"mqtt.topic_prefix", "topics are PREFIX/status|sample|fit|event|state (windlog/<station>)",
     WINDLOG_MEMBER(mqtt.topic_prefix)},
    {"mqtt.client_id", "MQTT client id (default windlogd-<station>)",
     WINDLOG_MEMBER(mqtt.client.client_id)},
    {"mqtt.qos", "0 or 1", WINDLOG_MEMBER(mqtt.client.qos), 0, 1},
    {"mqtt.retain_state", "retain .../state and .../fit", WINDLOG_MEMBER(mqtt.retain_state)},
    {"mqtt.discovery", "Home Assistant discovery configs", WINDLOG_MEMBER(mqtt.discovery)},
    {"mqtt.discovery_prefix", "Home Assistant's discovery prefix",
     WINDLOG_MEMBER(mqtt.discovery_prefix)},
    {"mqtt.queue_messages", "messages waiting for the broker before the oldest is dropped",
     WINDLOG_MEMBER(mqtt.client.queue_messages), 1, 1000000},
    {"mqtt.max_inflight", "messages sent and not yet acknowledged",
     WINDLOG_MEMBER(mqtt.client.max_inflight), 1, 65535},
    {"mqtt.keepalive_s", "MQTT keep-alive in s", WINDLOG_MEMBER(mqtt.client.keepalive_s), 5, 3600},
    {"mqtt.reconnect_min_s", "first reconnect delay in s (doubling, jittered)",
     WINDLOG_MEMBER(mqtt.client.reconnect_min_s), 0.05, 3600},
    {"mqtt.reconnect_max_s", "longest reconnect delay in s",
     WINDLOG_MEMBER(mqtt.client.reconnect_max_s), 0.05, 3600},
    {"log.level", "error | warning | notice | info | debug", parse_log_level},
};

#undef WINDLOG_MEMBER

template <class T>
Expected<void, ConfigError> bind_number(const std::string& key, const std::string& text, T& out,
                                        double lo, double hi) {
  double v = 0;
  bool ok = false;
  try {
    std::size_t used = 0;
    v = std::stod(text, &used);
    ok = used == text.size() && std::isfinite(v);
  } catch (const std::exception&) {
  }
  if (!ok) return unexpected(invalid(key + ": \"" + text + "\" is not a number"));
  if (v < lo || v > hi) {
    std::ostringstream msg;
    msg << key << ": " << v << " is outside [" << lo << ", " << hi << "]";
    return unexpected(invalid(msg.str()));
  }
  if constexpr (std::is_integral_v<T>) {
    if (std::floor(v) != v) return unexpected(invalid(key + ": must be an integer"));
  }
  out = static_cast<T>(v);
  return {};
}

Expected<void, ConfigError> bind_bool(const std::string& key, const std::string& text, bool& out) {
  if (text == "true" || text == "yes" || text == "1" || text == "on") {
    out = true;
  } else if (text == "false" || text == "no" || text == "0" || text == "off") {
    out = false;
  } else {
    return unexpected(invalid(key + ": \"" + text + "\" is not a boolean (true/false)"));
  }
  return {};
}

}  // namespace

std::span<const OptionSpec> option_specs() {
  return kOptions;
}

Expected<void, ConfigError> bind_option(const OptionSpec& o, const std::string& text, Config& c) {
  const std::string key = o.key;
  return std::visit(
      [&](auto binding) -> Expected<void, ConfigError> {
        if constexpr (std::is_same_v<decltype(binding), Parser>) {
          return binding(key, text, c);
        } else {
          auto& out = binding(c);
          using T = std::remove_reference_t<decltype(out)>;
          if constexpr (std::is_same_v<T, std::string>) {
            out = text;
            return {};
          } else if constexpr (std::is_same_v<T, bool>) {
            return bind_bool(key, text, out);
          } else {
            return bind_number(key, text, out, o.lo, o.hi);
          }
        }
      },
      o.bind);
}

}  // namespace windlog::daemon
