#include "daemon/api.hpp"

#include <charconv>
#include <nlohmann/json.hpp>

#include "common/version.hpp"
#include "daemon/fit_json.hpp"
#include "wind/models.hpp"

namespace windlog::daemon {

const char* const kVersion = "windlogd " WINDLOG_VERSION;

namespace {

using nlohmann::json;
using protocol::finite_or_null;

std::optional<std::int64_t> to_int(std::string_view text) {
  std::int64_t v = 0;
  const auto* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, v);
  if (r.ec != std::errc() || r.ptr != end) return std::nullopt;
  return v;
}

json optional_json(const std::optional<std::int64_t>& v) {
  return v ? json(*v) : json(nullptr);
}
json optional_json(const std::optional<double>& v) {
  return v ? json(*v) : json(nullptr);
}

server::HttpResponse ok(const json& body) {
  return {200, "application/json", body.dump(-1, ' ', false, json::error_handler_t::replace)};
}

server::HttpResponse store_failure(const store::StoreError& e) {
  if (e.code == store::StoreErrc::kNotFound) return json_error_response(404, "no such session");
  return json_error_response(503, "store: " + e.describe());
}

json session_json(const store::SessionRow& s) {
  return json{{"id", s.id},
              {"started_ms", s.info.started_ms},
              {"ended_ms", optional_json(s.ended_ms)},
              {"device", s.info.device_path},
              {"site", s.info.site},
              {"terrain", s.info.terrain},
              {"height_m", s.info.height_m},
              {"roughness_m", s.info.roughness_m},
              {"samples", s.sample_count},
              {"mean_speed_ms", optional_json(s.mean_speed_ms)},
              {"first_t_ms", optional_json(s.first_t_ms)},
              {"last_t_ms", optional_json(s.last_t_ms)},
              {"duration_ms", s.duration_ms()}};
}

json fit_json(const store::FitRow& f) {
  return json{{"id", f.id},
              {"t_ms", f.window_end_ms},
              {"window_start_ms", f.window_start_ms},
              {"window_samples", f.sample_count},
              {"A", finite_or_null(f.params.a)},
              {"B", finite_or_null(f.params.b)},
              {"alpha", finite_or_null(f.params.alpha)},
              {"beta", finite_or_null(f.params.beta)},
              {"gamma", finite_or_null(f.params.gamma)},
              {"A_se", finite_or_null(f.std_error.a)},
              {"B_se", finite_or_null(f.std_error.b)},
              {"alpha_se", finite_or_null(f.std_error.alpha)},
              {"beta_se", finite_or_null(f.std_error.beta)},
              {"gamma_se", finite_or_null(f.std_error.gamma)},
              {"mean_speed_ms", finite_or_null(f.mean_speed_ms)},
              {"max_speed_ms", finite_or_null(f.max_speed_ms)},
              {"sigma_ms", finite_or_null(f.sigma_ms)},
              {"ustar_ms", finite_or_null(f.ustar_ms)},
              {"turbulence_intensity", finite_or_null(f.turbulence_intensity)},
              {"cost", finite_or_null(f.cost)},
              {"logrms_fit", finite_or_null(f.logrms_fit)},
              {"logrms_kaimal", finite_or_null(f.logrms_kaimal)},
              {"fm", finite_or_null(f.fm)},
              {"gm", finite_or_null(f.gm)},
              {"fm_se", finite_or_null(f.fm_se)},
              {"gm_se", finite_or_null(f.gm_se)},
              {"converged", f.converged},
              {"mode", f.mode},
              {"prior", prior_json(f.prior)},
              {"identified", identified_json(f.identified)}};
}

}  // namespace

server::HttpResponse json_error_response(unsigned status, std::string_view message) {
  return {status, "application/json",
          json{{"error", message}}.dump(-1, ' ', false, json::error_handler_t::replace)};
}

store::Store* StoreApi::reader() {
  if (!reader_) {
    store::OpenOptions o;
    o.read_only = true;
    auto s = store::Store::open(db_path_, o);
    if (!s) return nullptr;
    reader_.emplace(std::move(*s));
  }
  return &*reader_;
}

std::optional<server::HttpResponse> StoreApi::get(std::string_view path,
                                                  const std::map<std::string, std::string>& query) {
  constexpr std::string_view kSessions = "/api/sessions";
  if (path.substr(0, kSessions.size()) != kSessions) return std::nullopt;
  store::Store* db = reader();
  if (!db) return json_error_response(503, "database not readable");
  std::string_view rest = path.substr(kSessions.size());
  if (rest.empty() || rest == "/") {
    auto rows = db->list_sessions();
    if (!rows) return store_failure(rows.error());
    json out = json::array();
    for (auto it = rows->rbegin(); it != rows->rend(); ++it) out.push_back(session_json(*it));
    return ok(out);
  }
  if (rest.front() != '/') return std::nullopt;
  rest.remove_prefix(1);
  const auto slash = rest.find('/');
  const auto id = to_int(rest.substr(0, slash));
  if (!id) return json_error_response(400, "session id must be an integer");
  const std::string_view what = slash == std::string_view::npos ? "" : rest.substr(slash + 1);
  if (what.empty()) {
    auto row = db->get_session(*id);
    if (!row) return store_failure(row.error());
    return ok(session_json(*row));
  }
  if (what == "fits") {
    auto session = db->get_session(*id);
    if (!session) return store_failure(session.error());
    auto fits = db->list_fits(*id);
    if (!fits) return store_failure(fits.error());
    json out = json::array();
    for (const auto& f : *fits) out.push_back(fit_json(f));
    return ok(out);
  }
  if (what == "samples") {
    store::TimeRange range;
    for (const auto& [key, target] : {std::pair{"from", &range.from_ms}, {"to", &range.to_ms}}) {
      if (const auto it = query.find(key); it != query.end()) {
        const auto v = to_int(it->second);
        if (!v) return json_error_response(400, std::string(key) + " must be integer Unix ms");
        *target = *v;
      }
    }
    auto session = db->get_session(*id);
    if (!session) return store_failure(session.error());
    json t = json::array(), speed = json::array();
    bool truncated = false;
    auto scanned = db->scan_samples(*id, range, [&](const store::SampleRow& r) {
      if (t.size() >= kMaxApiSampleRows) {
        truncated = true;
        return false;
      }
      t.push_back(r.t_ms);
      speed.push_back(r.speed_ms);
      return true;
    });
    if (!scanned) return store_failure(scanned.error());
    return ok(json{{"session", *id}, {"t_ms", t}, {"speed_ms", speed}, {"truncated", truncated}});
  }
  return json_error_response(404, "unknown path");
}

std::string hello_json(const StationSnapshot& s) {
  const Config& c = *s.config;
  protocol::HelloInfo h;
  h.server = kVersion;
  h.station = c.site.station;
  h.site = c.site.name;
  h.terrain = c.site.terrain;
  h.sensor_height_m = c.site.height_m;
  h.roughness_m = c.site.roughness_m;
  h.alpha = c.site.alpha;
  h.direction_deg = c.site.direction_deg;
  h.auth_required = !c.server.token.empty();
  h.model = s.model;
  h.field.rate_hz = c.field.rate_hz;
  h.field.points = static_cast<int>(c.field.points);
  h.field.spacing_m = c.field.spacing_m;
  h.field.lowcut_hz = c.field.lowcut_hz;
  h.field.lowband_delay_s = s.lowband_delay_s;
  h.field.history_s = c.field.history_s;
  h.field.coherence = std::string(wind::coherence_kind_name(c.field.coherence.kind));
  h.field.decay_u = c.field.coherence.decay_u;
  h.field.decay_v = c.field.coherence.decay_v;
  h.field.iec_scale_m = wind::iec_coherence_scale_m(c.site.height_m);
  h.field.lateral = std::string(wind::lateral_domain_name(c.field.lateral));
  h.device_status = device_status_name(s.device_status);
  h.device_port = s.device_port;
  h.limits = c.server.limits;
  return protocol::hello_json(h);
}

std::string status_json(const StationSnapshot& s) {
  const AppCounters& n = s.counters;
  json j{{"version", kVersion},
         {"uptime_s", s.uptime_s},
         {"session_id", s.session_id},
         {"samples", n.samples},
         {"samples_refused", n.samples_refused},
         {"last_sample_ms", s.last_sample_ms ? json(s.last_sample_ms) : json()},
         {"device", {{"status", device_status_name(s.device_status)}, {"port", s.device_port}}},
         {"model", json::parse(protocol::model_json(s.model))},
         {"fit_age_s", s.fit_age_s ? json(*s.fit_age_s) : json()},
         {"refits", n.refits},
         {"fits_failed", n.fits_failed},
         {"models_refused", n.models_refused},
         // The former total of both, kept for the clients that read it.
         {"refits_failed", n.fits_failed + n.models_refused},
         {"refits_skipped", n.refits_skipped},
         {"clients", s.clients},
         {"subscriptions", s.subscriptions},
         {"subscribers", s.subscribers},
         {"frames_rendered", s.hub.frames_rendered},
         {"frames_queued", s.hub.frames_delivered},
         // The former name of frames_queued, kept for the clients that read it.
         {"frames_sent", s.hub.frames_delivered},
         {"frames_dropped", s.server.frames_dropped},
         {"connections", s.connections},
         {"client_errors", s.server.client_errors},
         {"low_band_ms", s.low_band_ms},
         {"ingest", s.ingest},
         {"replay", s.replay},
         {"mqtt", s.mqtt}};
  if (s.store) {
    j["store"] = {{"flushes_ok", s.store->flushes_ok},
                  {"flush_failures", s.store->flush_failures},
                  {"samples_committed", s.store->samples_committed},
                  {"pending", s.store_pending}};
  }
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

server::HttpResponse api_get(const StationSnapshot& s, StoreApi& store_api, std::string_view path,
                             const std::map<std::string, std::string>& query) {
  if (path == "/api/status") return {200, "application/json", status_json(s)};
  if (path == "/api/spectrum") {
    if (!s.last_fit) return json_error_response(503, "no window has been fitted yet");
    return {200, "application/json",
            spectrum_json(*s.last_fit, s.config->site.height_m, s.model.window_samples, "fit")};
  }
  if (auto r = store_api.get(path, query)) return *r;
  return json_error_response(404, "unknown API path");
}

std::string spectrum_json(const wind::FitResult& fit, double height_m, int window_samples,
                          std::string_view source) {
  auto model = [&](wind::ModelKind kind) { return wind::fitted_model(fit, height_m, kind); };
  const auto& n = fit.binned.freq_hz;
  auto curve = [&](const wind::SpectrumModel& m) {
    json s = json::array();
    for (double f : n) s.push_back(m.psd(f));
    return json{{"n_hz", n}, {"s", s}};
  };
  json out{{"window_samples", window_samples},
           {"height_m", height_m},
           {"mean_speed_ms", fit.stats.mean_speed_ms},
           {"ustar_ms", fit.stats.ustar_ms},
           {"sigma_ms", fit.stats.sigma_ms},
           {"source", source},
           {"converged", fit.converged},
           {"measured", {{"n_hz", n}, {"s", fit.binned.psd}, {"count", fit.binned.count}}},
           {"olesen", curve(model(wind::ModelKind::kOlesen))},
           {"kaimal", curve(model(wind::ModelKind::kKaimalU))},
           {"kolmogorov", curve(model(wind::ModelKind::kKolmogorov))}};
  return out.dump(-1, ' ', false, json::error_handler_t::replace);
}

}  // namespace windlog::daemon
