#include "wind/taylor.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace windlog::wind {
namespace {

// Lateral interpolation stencil for y: points p0 and p0 + 1 (clamped) with weight frac on p1.
// On a periodic domain y wraps with period points * spacing, and point M - 1 neighbours 0.
struct Stencil {
  std::size_t i0 = 0, i1 = 0;
  float frac = 0.0f;
};

Stencil lateral(double y_m, double spacing_m, std::size_t points, bool periodic = false) {
  if (periodic) {
    const auto m = static_cast<double>(points);
    double pos = std::fmod(y_m / spacing_m, m);
    if (pos < 0) pos += m;
    Stencil s;
    s.i0 = std::min(static_cast<std::size_t>(pos), points - 1);
    s.i1 = (s.i0 + 1) % points;
    s.frac = static_cast<float>(pos - static_cast<double>(s.i0));
    return s;
  }
  const double pos = std::clamp(y_m / spacing_m, 0.0, static_cast<double>(points - 1));
  Stencil s;
  s.i0 = std::min(static_cast<std::size_t>(pos), points - 1);
  s.i1 = std::min(s.i0 + 1, points - 1);
  s.frac = static_cast<float>(pos - static_cast<double>(s.i0));
  return s;
}

Expected<void, SynthesisError> check_spans(const TaylorGrid& grid, std::span<float> u_out,
                                           std::span<float> v_out) {
  const std::size_t need = grid.nx * grid.ny;
  if (u_out.size() != need || v_out.size() != need) {
    return unexpected(SynthesisError{SynthesisErrc::kSizeMismatch,
                                     "taylor: a " + std::to_string(grid.nx) + " x " +
                                         std::to_string(grid.ny) + " grid needs spans of " +
                                         std::to_string(need)});
  }
  return {};
}

SynthesisError speed_error() {
  return SynthesisError{SynthesisErrc::kInvalidModel, "taylor: convection speed must be > 0"};
}

}  // namespace

double taylor_lag_s(double x_m, double convect_speed_ms) {
  return x_m / convect_speed_ms;
}

Expected<void, SynthesisError> sample_field(const Field& field, const TaylorGrid& grid, double t_s,
                                            std::span<float> u_out, std::span<float> v_out) {
  if (auto ok = check_spans(grid, u_out, v_out); !ok) return ok;
  if (!(field.mean_speed_ms > 0)) return unexpected(speed_error());
  if (field.points == 0 || field.samples == 0 || !(field.dt_s > 0)) {
    return unexpected(SynthesisError{SynthesisErrc::kInvalidLength, "taylor: empty field"});
  }
  const double period_s = static_cast<double>(field.samples) * field.dt_s;
  for (std::size_t i = 0; i < grid.nx; ++i) {
    const double x_m = static_cast<double>(i) * grid.dx_m;
    double tau = std::fmod(t_s - taylor_lag_s(x_m, field.mean_speed_ms), period_s);
    if (tau < 0) tau += period_s;
    const double pos = tau / field.dt_s;
    const auto k0 = std::min(static_cast<std::size_t>(pos), field.samples - 1);
    const std::size_t k1 = (k0 + 1) % field.samples;  // the block is periodic
    const auto ft = static_cast<float>(pos - static_cast<double>(k0));
    for (std::size_t j = 0; j < grid.ny; ++j) {
      const Stencil s = lateral(static_cast<double>(j) * grid.dy_m, field.spacing_m, field.points,
                                field.lateral == LateralDomain::kPeriodic);
      auto at = [&](const std::vector<float>& c, std::size_t p) {
        const float a = c[p * field.samples + k0];
        const float b = c[p * field.samples + k1];
        return a + ft * (b - a);
      };
      const float u0 = at(field.u, s.i0), u1 = at(field.u, s.i1);
      const float v0 = at(field.v, s.i0), v1 = at(field.v, s.i1);
      u_out[j * grid.nx + i] = u0 + s.frac * (u1 - u0);
      v_out[j * grid.nx + i] = v0 + s.frac * (v1 - v0);
    }
  }
  return {};
}

Expected<TaylorHistory, SynthesisError> TaylorHistory::create(std::size_t points,
                                                              std::size_t capacity, double dt_s,
                                                              double spacing_m,
                                                              LateralDomain lateral) {
  if (points == 0 || capacity < 2) {
    return unexpected(SynthesisError{SynthesisErrc::kInvalidLength,
                                     "TaylorHistory: needs points >= 1 and capacity >= 2"});
  }
  if (!(dt_s > 0) || !(spacing_m > 0)) {
    return unexpected(SynthesisError{SynthesisErrc::kInvalidTimeStep,
                                     "TaylorHistory: dt_s and spacing_m must be > 0"});
  }
  TaylorHistory h;
  h.points_ = points;
  h.capacity_ = capacity;
  h.dt_s_ = dt_s;
  h.spacing_m_ = spacing_m;
  h.periodic_ = lateral == LateralDomain::kPeriodic;
  h.u_.assign(points * capacity, 0.0f);
  h.v_.assign(points * capacity, 0.0f);
  return h;
}

Expected<void, SynthesisError> TaylorHistory::push(std::size_t samples, std::span<const float> u,
                                                   std::span<const float> v) {
  if (u.size() != samples * points_ || v.size() != samples * points_) {
    return unexpected(SynthesisError{SynthesisErrc::kSizeMismatch,
                                     "TaylorHistory::push: spans must hold samples * points"});
  }
  for (std::size_t k = 0; k < samples; ++k) {
    std::copy_n(u.data() + k * points_, points_, u_.data() + head_ * points_);
    std::copy_n(v.data() + k * points_, points_, v_.data() + head_ * points_);
    head_ = (head_ + 1) % capacity_;
  }
  filled_ = std::min(capacity_, filled_ + samples);
  return {};
}

double TaylorHistory::history_s() const {
  return filled_ > 0 ? static_cast<double>(filled_ - 1) * dt_s_ : 0.0;
}

Expected<void, SynthesisError> TaylorHistory::sample(const TaylorGrid& grid,
                                                     double convect_speed_ms, double behind_s,
                                                     std::span<float> u_out,
                                                     std::span<float> v_out) const {
  if (auto ok = check_spans(grid, u_out, v_out); !ok) return ok;
  if (!(convect_speed_ms > 0)) return unexpected(speed_error());
  if (filled_ == 0) {
    return unexpected(
        SynthesisError{SynthesisErrc::kInvalidLength, "TaylorHistory::sample: nothing pushed"});
  }
  const std::size_t newest = (head_ + capacity_ - 1) % capacity_;
  const double max_lag = static_cast<double>(filled_ - 1);
  for (std::size_t i = 0; i < grid.nx; ++i) {
    const double x_m = static_cast<double>(i) * grid.dx_m;
    const double lag =
        std::clamp((behind_s + taylor_lag_s(x_m, convect_speed_ms)) / dt_s_, 0.0, max_lag);
    const auto l0 = static_cast<std::size_t>(lag);
    const std::size_t l1 = std::min(l0 + 1, filled_ - 1);
    const auto frac = static_cast<float>(lag - static_cast<double>(l0));
    const std::size_t s0 = (newest + capacity_ - l0) % capacity_;  // newer of the two
    const std::size_t s1 = (newest + capacity_ - l1) % capacity_;
    for (std::size_t j = 0; j < grid.ny; ++j) {
      const Stencil s = lateral(static_cast<double>(j) * grid.dy_m, spacing_m_, points_, periodic_);
      auto at = [&](const std::vector<float>& c, std::size_t p) {
        const float a = c[s0 * points_ + p];
        const float b = c[s1 * points_ + p];
        return a + frac * (b - a);
      };
      const float u0 = at(u_, s.i0), u1 = at(u_, s.i1);
      const float v0 = at(v_, s.i0), v1 = at(v_, s.i1);
      u_out[j * grid.nx + i] = u0 + s.frac * (u1 - u0);
      v_out[j * grid.nx + i] = v0 + s.frac * (v1 - v0);
    }
  }
  return {};
}

}  // namespace windlog::wind
