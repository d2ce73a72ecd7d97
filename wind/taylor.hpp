#pragma once
// Taylor's frozen-turbulence hypothesis (paper Eq. 12): u(x, y, t) = u(x - tU, y, 0). The series
// recorded on the lateral line x = 0 is convected downstream at U, so the value at streamwise
// distance x is the line's value x/U seconds earlier:
//   value(x, y, t) = series(y, t - x / U),
// with linear interpolation in y between the lateral points (spacing_m apart, y clamped to the
// line's extent, or wrapped with period points * spacing_m on a periodic lateral domain) and
// linear interpolation in time between samples.
//
// Grids: nx x ny nodes at x_i = i dx_m (downstream, i < nx), y_j = j dy_m (lateral, j < ny),
// written row-major out[j * nx + i].

#include <cstddef>
#include <span>
#include <vector>

#include "common/expected.hpp"
#include "wind/field.hpp"
#include "wind/synthesis_error.hpp"

namespace windlog::wind {

struct TaylorGrid {
  std::size_t nx = 1, ny = 1;
  double dx_m = 1.0, dy_m = 1.0;
};

// Time lag of streamwise position x_m: x / U. Requires convect_speed_ms > 0.
double taylor_lag_s(double x_m, double convect_speed_ms);

// Samples a Field (periodic in time with period samples * dt_s, as an IFFT block is) at time
// t_s, convected at field.mean_speed_ms. Spans must hold nx * ny values (else kSizeMismatch).
// Fails (kInvalidModel) if field.mean_speed_ms <= 0.
Expected<void, SynthesisError> sample_field(const Field& field, const TaylorGrid& grid, double t_s,
                                            std::span<float> u_out, std::span<float> v_out);

// A ring buffer of the most recent `capacity` time steps of a time-major stream (as
// StreamGenerator::next emits it, or the daemon's assembled speed), sampled on a grid. Allocates
// only in create(). Thread-compatible.
class TaylorHistory {
 public:
  // Requires points >= 1, capacity >= 2, dt_s > 0, spacing_m > 0. kPeriodic wraps y.
  static Expected<TaylorHistory, SynthesisError> create(
      std::size_t points, std::size_t capacity, double dt_s, double spacing_m,
      LateralDomain lateral = LateralDomain::kLine);

  // Appends `samples` steps; u and v are time-major [k * points + p] with samples * points values.
  Expected<void, SynthesisError> push(std::size_t samples, std::span<const float> u,
                                      std::span<const float> v);

  std::size_t size() const { return filled_; }  // steps held, <= capacity
  // The longest x / U that can be sampled without clamping, in seconds.
  double history_s() const;

  // Values at time (newest - behind_s - x/U). Lags beyond the oldest held step are clamped to
  // it. Fails if nothing was pushed, convect_speed_ms <= 0, or the spans are not nx * ny.
  Expected<void, SynthesisError> sample(const TaylorGrid& grid, double convect_speed_ms,
                                        double behind_s, std::span<float> u_out,
                                        std::span<float> v_out) const;

 private:
  TaylorHistory() = default;
  std::size_t points_ = 0, capacity_ = 0, head_ = 0, filled_ = 0;
  double dt_s_ = 1.0, spacing_m_ = 1.0;
  bool periodic_ = false;
  std::vector<float> u_, v_;  // [slot * points + p]
};

}  // namespace windlog::wind
