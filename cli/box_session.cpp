#include "cli/box_session.hpp"

#include <cmath>

#include "store/store.hpp"
#include "wind/profile.hpp"

namespace windlog::cli {

Expected<BoxSessionModel, std::string> load_box_session(const std::string& db, std::int64_t session,
                                                        std::optional<std::int64_t> fit_id,
                                                        bool with_samples) {
  store::OpenOptions options;
  options.read_only = true;
  auto st = store::Store::open(db, options);
  if (!st) return unexpected(st.error().describe());
  auto row = st->get_session(session);
  if (!row) return unexpected(row.error().describe());
  auto fits = st->list_fits(session);
  if (!fits) return unexpected(fits.error().describe());
  if (fits->empty())
    return unexpected("session " + std::to_string(session) +
                      " has no fit (record at least one window, or run windlog refit " +
                      std::to_string(session) + ")");
  const store::FitRow* fit = &fits->back();
  if (fit_id) {
    fit = nullptr;
    for (const auto& f : *fits)
      if (f.id == *fit_id) fit = &f;
    if (fit == nullptr)
      return unexpected("session " + std::to_string(session) + " has no fit " +
                        std::to_string(*fit_id) + " (windlog fits " + std::to_string(session) +
                        " lists them)");
  }
  BoxSessionModel m;
  m.session = session;
  m.fit_id = fit->id;
  m.sensor_height_m = row->info.height_m;
  m.roughness_m = row->info.roughness_m;
  m.terrain = row->info.terrain;
  const auto terrain = wind::terrain_by_name(row->info.terrain);
  m.alpha = terrain ? terrain->alpha : wind::terrain_nearest_roughness(m.roughness_m).alpha;
  m.sensor_speed_ms = fit->mean_speed_ms;
  m.sigma_ms = fit->sigma_ms;
  if (fit->sample_count > 1 && fit->window_end_ms > fit->window_start_ms)
    m.sensor_dt_s = 1e-3 * static_cast<double>(fit->window_end_ms - fit->window_start_ms) /
                    static_cast<double>(fit->sample_count - 1);
  wind::SessionTurbulence t;
  t.olesen = {fit->params.a, fit->params.b, fit->params.alpha, fit->params.beta, fit->params.gamma};
  t.height_m = m.sensor_height_m;
  t.mean_speed_ms = m.sensor_speed_ms;
  t.sigma_ms = m.sigma_ms;
  t.sensor_dt_s = m.sensor_dt_s;
  t.window_samples = static_cast<double>(fit->sample_count);
  auto spectra = wind::session_spectra(t);
  if (!spectra)
    return unexpected("fit " + std::to_string(fit->id) + " of session " + std::to_string(session) +
                      " cannot make a spectrum (U " + std::to_string(m.sensor_speed_ms) +
                      " m/s, sigma " + std::to_string(m.sigma_ms) + " m/s)");
  m.spectra = *spectra;
  if (with_samples) {
    auto scanned = st->scan_samples(session, {}, [&](const store::SampleRow& s) {
      m.speeds_ms.push_back(s.speed_ms);
      return true;
    });
    if (!scanned) return unexpected(scanned.error().describe());
    if (m.speeds_ms.size() < 16)
      return unexpected("session " + std::to_string(session) + " has only " +
                        std::to_string(m.speeds_ms.size()) +
                        " samples, too few for --constrain-low-band");
  }
  return m;
}

}  // namespace windlog::cli
