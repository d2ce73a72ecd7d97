#pragma once
// Server -> client JSON messages of protocol v1 (docs/protocol.md sections 2, 3, 5, 6). Pure
// builders from plain value types; the daemon fills the structs, the server sends the strings.

#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "protocol/client_message.hpp"
#include "wind/models.hpp"

namespace windlog::protocol {

inline constexpr int kProtocolVersion = 1;

// A number as every JSON the daemon writes carries it: finite, or null where it is not
// computable (NaN) or infinite (JSON has neither).
nlohmann::json finite_or_null(double v);

// What a fit knows about its own parameters (section 5, keys "std_error", "identified",
// "prior"): posterior 1-sigma (NaN where not computable), whether the window determined each
// shape parameter and the peak, and the prior it was fitted with (wind/fit_prior.hpp).
struct ModelPosterior {
  wind::OlesenParams std_error{};  // 1-sigma of A, B, alpha, beta, gamma; NaN where unknown
  double fm_se = 0, gm_se = 0;     // 1-sigma of fm and gm; NaN where unknown (paper mode)
  bool alpha_identified = false, gamma_identified = false;
  bool fm_identified = false, gm_identified = false;
  std::string prior = "none";  // FitPrior::source: "none", "kaimal", "case1".."case3", "custom"
  bool sequential = false;     // the prior was the previous window's posterior (next_prior)
};

// The live model as announced to clients (section 5).
struct ModelInfo {
  bool is_default = true;  // "source": "default" until the first fit, then "fit"
  std::string preset;      // the configured default preset ("case1", ..., "kaimal"); "" for fits
  std::string kind = "olesen";  // wind::model_kind_name of the family
  wind::OlesenParams params{};
  // The peak of G(f) (wind::olesen_peak of params): reduced frequency f_m and G_m = nS/u*^2 there.
  double fm = 0, gm = 0;
  double mean_speed_ms = 0, sigma_ms = 0, ustar_ms = 0, height_m = 0;
  std::optional<std::int64_t> fit_id;
  std::optional<std::int64_t> fitted_at_ms;
  int window_samples = 0;
  std::optional<ModelPosterior> posterior;  // fits only; absent for the default model
};

struct FieldInfo {
  double rate_hz = 60;
  int points = 64;
  double spacing_m = 0.5;
  double lowcut_hz = 0.05;
  double lowband_delay_s = 0;
  double history_s = 60;
  // Lateral coherence of the points (docs/protocol.md section 8): "davenport", "iec" or "none";
  // decay_u/decay_v only for davenport, iec_scale_m (L_c) only for iec.
  std::string coherence = "none";
  double decay_u = 0, decay_v = 0, iec_scale_m = 0;
  std::string lateral = "line";  // or "periodic"
};

struct HelloInfo {
  std::string server = "windlogd";
  std::string station, site, terrain;
  double sensor_height_m = 3, roughness_m = 0.3, alpha = 0.22, direction_deg = 0;
  bool auth_required = false;
  ModelInfo model;
  FieldInfo field;
  // The meter link: "connected", "disconnected", "silent" or "reconnecting" (section 6).
  std::string device_status = "disconnected";
  std::string device_port;
  Limits limits;
};

std::string hello_json(const HelloInfo& hello);
std::string error_json(const ProtocolError& error);
std::string subscribed_json(const Subscription& sub, std::size_t frame_bytes);
std::string unsubscribed_json();
std::string pong_json(std::string_view id_json, std::int64_t server_time_us);

// The model object alone, as JSON text (also used by /api/status).
std::string model_json(const ModelInfo& model);

std::string model_event_json(const ModelInfo& model, double crossfade_s);
std::string fit_failed_event_json(std::string_view reason, int window_samples);
std::string fit_event_json(std::optional<std::int64_t> fit_id, bool converged, double cost,
                           const ModelInfo& model);
// status: one of the device_status names of HelloInfo.
std::string device_event_json(std::string_view status, std::string_view port,
                              std::string_view detail);
std::string dropped_event_json(std::uint64_t dropped, std::uint64_t total_dropped);
std::string sample_json(std::int64_t t_ms, double speed_ms);

}  // namespace windlog::protocol
