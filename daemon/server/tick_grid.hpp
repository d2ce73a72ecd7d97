#pragma once
// The common time grid of every subscription group's ticks: tick k of a group at rate r is at
// field time k / r on the field clock (FrameSource::field_time_s), whenever the group started.
// Two groups with the same rate therefore carry equal field_time_s at the same instants, and
// groups of different rates meet wherever their grids coincide (k / 30 == 2k / 60 exactly: each
// is the correctly rounded quotient of the same real number). A client mixing two grids (near
// and far) lines their frames up by field_time_s alone.

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace windlog::daemon::server {

// The index of the first grid instant at or after now_s (field seconds, >= 0), at rate_hz > 0.
// A tiny tolerance keeps a group started exactly on an instant from waiting a whole period
// because of the rounding of now_s * rate_hz.
inline std::uint64_t first_tick_index(double now_s, double rate_hz) {
  const double k = std::ceil(std::max(0.0, now_s) * rate_hz - 1e-9);
  return static_cast<std::uint64_t>(std::max(0.0, k));
}

// Field time of grid instant k: the division, not t0 + k * period, so every group that reaches
// instant k computes the very same double.
inline double tick_time_s(std::uint64_t k, double rate_hz) {
  return static_cast<double>(k) / rate_hz;
}

}  // namespace windlog::daemon::server
