#pragma once
// What the live field (daemon/live_field.hpp) is told: the [field] section of the configuration
// and the site's values it needs. Kept apart from live_field.hpp so that the configuration does
// not pull in the generator.

#include <cstddef>
#include <cstdint>

#include "wind/coherence.hpp"

namespace windlog::daemon {

struct LiveFieldOptions {
  std::size_t points = 64;
  double spacing_m = 0.5;
  double rate_hz = 60;  // generator rate; subscriptions sample it
  double lowcut_hz = 0.05;
  double history_s = 60;
  std::uint64_t seed = 0;  // 0: seeded from the clock
  double sensor_height_m = 3;
  double alpha = 0.22;  // power-law exponent
  double direction_deg = 0;
  double initial_speed_ms = 3;  // low band before the first sample
  double ahead_s = 1.0;         // how far the generator runs ahead
  // Lateral coherence of the points (docs/synthesis.md): Davenport by default.
  wind::CoherenceModel coherence{wind::CoherenceKind::kDavenport};
  bool decay_given = false;  // field.coherence_decay was set (it needs davenport)
  // kPeriodic: the points are a periodic domain and the field tiles across y (grids wider
  // than points x spacing_m wrap instead of clamping at the line's ends).
  wind::LateralDomain lateral = wind::LateralDomain::kLine;
};

}  // namespace windlog::daemon
