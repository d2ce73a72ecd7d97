#include "protocol/server_message.hpp"

#include <cmath>

#include <nlohmann/json.hpp>

namespace windlog::protocol {
namespace {

using nlohmann::json;

json optional_json(const std::optional<std::int64_t>& v) {
  return v ? json(*v) : json(nullptr);
}

json model_object(const ModelInfo& m) {
  json o{{"source", m.is_default ? "default" : "fit"},
         {"preset", m.preset.empty() ? json(nullptr) : json(m.preset)},
         {"kind", m.kind},
         {"A", m.params.A},
         {"B", m.params.B},
         {"alpha", m.params.alpha},
         {"beta", m.params.beta},
         {"gamma", m.params.gamma},
         {"fm", m.fm},
         {"gm", m.gm},
         {"mean_speed_ms", m.mean_speed_ms},
         {"sigma_ms", m.sigma_ms},
         {"ustar_ms", m.ustar_ms},
         {"height_m", m.height_m},
         {"fit_id", optional_json(m.fit_id)},
         {"fitted_at_ms", optional_json(m.fitted_at_ms)},
         {"window_samples", m.window_samples}};
  if (m.posterior) {
    const ModelPosterior& p = *m.posterior;
    o["std_error"] = json{{"A", finite_or_null(p.std_error.A)},
                          {"B", finite_or_null(p.std_error.B)},
                          {"alpha", finite_or_null(p.std_error.alpha)},
                          {"beta", finite_or_null(p.std_error.beta)},
                          {"gamma", finite_or_null(p.std_error.gamma)},
                          {"fm", finite_or_null(p.fm_se)},
                          {"gm", finite_or_null(p.gm_se)}};
    o["identified"] = json{{"alpha", p.alpha_identified},
                           {"gamma", p.gamma_identified},
                           {"fm", p.fm_identified},
                           {"gm", p.gm_identified}};
    o["prior"] = json{{"source", p.prior}, {"sequential", p.sequential}};
  }
  return o;
}

json coherence_object(const FieldInfo& f) {
  json c{{"model", f.coherence}, {"lateral", f.lateral}};
  if (f.coherence == "davenport") {
    c["decay_u"] = f.decay_u;
    c["decay_v"] = f.decay_v;
  } else if (f.coherence == "iec") {
    c["scale_m"] = f.iec_scale_m;
  }
  return c;
}

json event(std::string_view name) {
  return json{{"type", "event"}, {"event", name}};
}

}  // namespace

json finite_or_null(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

std::string hello_json(const HelloInfo& h) {
  const Limits& l = h.limits;
  json msg{{"type", "hello"},
           {"protocol", kProtocolVersion},
           {"server", h.server},
           {"station", h.station},
           {"site", h.site},
           {"sensor_height_m", h.sensor_height_m},
           {"terrain", h.terrain},
           {"roughness_m", h.roughness_m},
           {"alpha", h.alpha},
           {"direction_deg", h.direction_deg},
           {"auth_required", h.auth_required},
           {"model", model_object(h.model)},
           {"field",
            {{"rate_hz", h.field.rate_hz},
             {"points", h.field.points},
             {"spacing_m", h.field.spacing_m},
             {"lowcut_hz", h.field.lowcut_hz},
             {"lowband_delay_s", h.field.lowband_delay_s},
             {"history_s", h.field.history_s},
             {"coherence", coherence_object(h.field)}}},
           {"device", {{"status", h.device_status}, {"port", h.device_port}}},
           {"limits",
            {{"max_clients", l.max_clients},
             {"max_nx", l.max_nx},
             {"max_ny", l.max_ny},
             {"max_grid_cells", l.max_grid_cells},
             {"min_rate_hz", l.min_rate_hz},
             {"max_rate_hz", l.max_rate_hz},
             {"max_message_bytes", l.max_message_bytes},
             {"queue_frames", l.queue_frames}}}};
  return msg.dump();
}

std::string error_json(const ProtocolError& e) {
  json msg{{"type", "error"}, {"code", error_code_name(e.code)}, {"message", e.message}};
  if (!e.field.empty()) msg["field"] = e.field;
  // Client text is echoed in messages; replace invalid UTF-8 rather than throw.
  return msg.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string subscribed_json(const Subscription& s, std::size_t frame_bytes) {
  json components = json::array();
  if (s.u) components.push_back("u");
  if (s.v) components.push_back("v");
  json channels = json::array();
  if (s.samples) channels.push_back("samples");
  if (s.fits) channels.push_back("fits");
  json msg{{"type", "subscribed"},
           {"subscription",
            {{"grid",
              {{"nx", s.grid.nx}, {"ny", s.grid.ny}, {"dx_m", s.grid.dx_m}, {"dy_m", s.grid.dy_m}}},
             {"rate_hz", s.rate_hz},
             {"height_m", s.height_m},
             {"components", components},
             {"channels", channels},
             {"encoding", encoding_name(s.encoding)}}},
           {"frame_bytes", frame_bytes}};
  return msg.dump();
}

std::string unsubscribed_json() {
  return R"({"type":"unsubscribed"})";
}

std::string pong_json(std::string_view id_json, std::int64_t server_time_us) {
  const json id = json::parse(id_json, nullptr, false);
  return json{{"type", "pong"},
              {"id", id.is_discarded() ? json(nullptr) : id},
              {"server_time_us", server_time_us}}
      .dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string model_json(const ModelInfo& model) {
  return model_object(model).dump();
}

std::string model_event_json(const ModelInfo& model, double crossfade_s) {
  json msg = event("model");
  msg["model"] = model_object(model);
  msg["crossfade_s"] = crossfade_s;
  return msg.dump();
}

std::string fit_failed_event_json(std::string_view reason, int window_samples) {
  json msg = event("fit_failed");
  msg["reason"] = reason;
  msg["window_samples"] = window_samples;
  return msg.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string fit_event_json(std::optional<std::int64_t> fit_id, bool converged, double cost,
                           const ModelInfo& model) {
  json msg = event("fit");
  msg["fit_id"] = optional_json(fit_id);
  msg["converged"] = converged;
  msg["cost"] = cost;
  msg["model"] = model_object(model);
  return msg.dump();
}

std::string device_event_json(std::string_view status, std::string_view port,
                              std::string_view detail) {
  json msg = event("device");
  msg["status"] = status;
  msg["port"] = port;
  msg["detail"] = detail;
  return msg.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string dropped_event_json(std::uint64_t dropped, std::uint64_t total_dropped) {
  json msg = event("dropped");
  msg["dropped"] = dropped;
  msg["total_dropped"] = total_dropped;
  return msg.dump();
}

std::string sample_json(std::int64_t t_ms, double speed_ms) {
  return json{{"type", "sample"}, {"t_ms", t_ms}, {"speed_ms", speed_ms}}.dump();
}

}  // namespace windlog::protocol
