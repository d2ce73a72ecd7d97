#pragma once
// `windlog box --session`: a recorded session's fit as a box model, and its recorded series for
// --constrain-low-band (cli/box_session.cpp, docs/boxes.md).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/expected.hpp"
#include "wind/box_spectra.hpp"

namespace windlog::cli {

struct BoxSessionModel {
  std::int64_t session = 0, fit_id = 0;
  wind::SessionSpectra spectra;
  double sensor_height_m = 0, sensor_speed_ms = 0, sensor_dt_s = 1.0, sigma_ms = 0;
  double alpha = 0, roughness_m = 0;  // the site's Table 2 exponent and z0
  std::string terrain;
  std::vector<double> speeds_ms;  // the recorded series (with_samples only)
};

// Loads the session's fit `fit_id` (default: its last) and, with with_samples, its speeds.
// Errors (missing database, session or fit, a session without fits, an unusable fit) are
// messages for the user: exit 2.
Expected<BoxSessionModel, std::string> load_box_session(const std::string& db, std::int64_t session,
                                                        std::optional<std::int64_t> fit_id,
                                                        bool with_samples);

}  // namespace windlog::cli
