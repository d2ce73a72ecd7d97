#pragma once
// The JSON API's store-backed routes and the spectrum document (docs/protocol.md section 9).
// /api/status is assembled by the app, which owns the live state. Runs on the loop's thread;
// reads go through their own read-only store connection (WAL: they never block the writer).

#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "daemon/server/server_context.hpp"
#include "schema/store.hpp"
#include "wind/fit.hpp"

namespace windlog::daemon {

inline constexpr std::size_t kMaxApiSampleRows = 100000;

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
