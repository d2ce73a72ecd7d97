#pragma once
// What the daemon tells its clients: the hello (docs/protocol.md section 2) and the JSON API
// (section 10), /api/status and /api/spectrum from a StationSnapshot of the live state, the
// session routes from the store. Runs on the loop's thread; store reads go through their own
// read-only connection (WAL: they never block the writer).

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "daemon/config.hpp"
#include "daemon/device_status.hpp"
#include "daemon/server/server_context.hpp"
#include "protocol/server_message.hpp"
#include "store/store.hpp"
#include "wind/fit.hpp"

namespace windlog::daemon {

// "windlogd MAJOR.MINOR.PATCH": --version, the hello's "server", /api/status "version" and the
// MQTT discovery sw_version. Defined in api.cpp from the generated common/version.hpp.
extern const char* const kVersion;
inline constexpr std::size_t kMaxApiSampleRows = 100000;

struct AppCounters {
  std::uint64_t samples = 0;
  std::uint64_t samples_refused = 0;  // store.append errors
  std::uint64_t refits = 0;           // fits that came back, whatever their outcome
  std::uint64_t fits_failed = 0;      // the fitter's error, or no convergence
  std::uint64_t models_refused = 0;   // converged, but the live field refused the model
  std::uint64_t refits_skipped = 0;   // previous fit still running
  std::uint64_t events_failed = 0;    // record_event errors
};

// The daemon's state at one moment, as the hello and /api/status report it. Built by the app
// for each request; the pointers are the app's and valid while the request is handled.
struct StationSnapshot {
  const Config* config = nullptr;             // the running configuration; never null
  protocol::ModelInfo model;                  // the live model
  const wind::FitResult* last_fit = nullptr;  // the live model's fit; null before the first swap
  std::optional<double> fit_age_s;            // seconds since that swap
  double uptime_s = 0;
  store::SessionId session_id = 0;
  std::int64_t last_sample_ms = 0;  // 0: no sample yet
  DeviceStatus device_status = DeviceStatus::kDisconnected;
  std::string device_port;  // the port in use, else the configured device.port
  AppCounters counters;
  // The stream server.
  std::size_t clients = 0, subscriptions = 0, subscribers = 0;
  server::HubCounters hub;
  server::ServerCounters server;
  int connections = 0;
  // The live field.
  double low_band_ms = 0;
  double lowband_delay_s = 0;
  nlohmann::json ingest = nlohmann::json::object();  // Ingest::counters_json()
  nlohmann::json replay;                             // Ingest::replay_json(); null: a port
  nlohmann::json mqtt = {{"enabled", false}};        // MqttBridge::status_json()
  std::optional<store::WriterCounters> store;        // unset while no store is open
  std::size_t store_pending = 0;                     // samples buffered, not yet committed
};

std::string hello_json(const StationSnapshot& s);
std::string status_json(const StationSnapshot& s);

class StoreApi;
// GET /api/...: /api/status, /api/spectrum (503 before the first fit), else the store's routes
// (StoreApi), else 404.
server::HttpResponse api_get(const StationSnapshot& s, StoreApi& store_api, std::string_view path,
                             const std::map<std::string, std::string>& query);

class StoreApi {
 public:
  explicit StoreApi(std::string db_path) : db_path_(std::move(db_path)) {}

  // /api/sessions, /api/sessions/ID/fits, /api/sessions/ID/samples; nullopt for other paths.
  std::optional<server::HttpResponse> get(std::string_view path,
                                          const std::map<std::string, std::string>& query);

 private:
  store::Store* reader();  // opened on first use (the writer has created the file by then)

  std::string db_path_;
  std::optional<store::Store> reader_;
};

// The binned periodogram of a fit's window and the fitted Olesen, Kaimal-Simiu and Kolmogorov
// spectra at the same frequencies, dimensional S(n) in m^2 s^-2 Hz^-1.
std::string spectrum_json(const wind::FitResult& fit, double height_m, int window_samples,
                          std::string_view source);

server::HttpResponse json_error_response(unsigned status, std::string_view message);

}  // namespace windlog::daemon
