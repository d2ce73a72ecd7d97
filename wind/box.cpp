#include "wind/box.hpp"

#include <algorithm>
#include <cmath>

#include "wind/box_embedding.hpp"
#include "wind/box_exact.hpp"
#include "wind/profile.hpp"

namespace windlog::wind {
namespace {

constexpr std::size_t kRowAlignFloats = 16;  // 64-byte rows: every row has FFTW's alignment

std::size_t row_stride(std::size_t nt) {
  return (nt + 2 + kRowAlignFloats - 1) / kRowAlignFloats * kRowAlignFloats;
}

}  // namespace

Box::Box(BoxPlane plane_in, std::size_t n1_in, std::size_t n2_in, std::size_t nt_in,
         int components_in)
    : plane(plane_in),
      n1(n1_in),
      n2(n2_in),
      nt(nt_in),
      components(components_in),
      mean_u_ms(n2_in, 0.0),
      stride_(row_stride(nt_in)),
      data_(static_cast<std::size_t>(components_in) * n1_in * n2_in * row_stride(nt_in)) {
  if (data_.data() != nullptr) std::fill_n(data_.data(), data_.size(), 0.0f);
}

std::vector<double> box_mean_profile(const BoxSpec& spec) {
  std::vector<double> u(spec.n2, spec.hub_speed_ms);
  if (spec.plane == BoxPlane::kHorizontal) return u;
  const double ustar =
      spec.profile == BoxProfile::kLog
          ? friction_velocity(spec.hub_speed_ms, spec.hub_height_m, spec.profile_roughness_m)
          : 0.0;
  for (std::size_t i = 0; i < spec.n2; ++i) {
    const double z = spec.z_bottom_m + spec.d2_m * static_cast<double>(i);
    if (spec.profile == BoxProfile::kPower)
      u[i] = power_law_speed(spec.hub_speed_ms, spec.hub_height_m, z, spec.profile_alpha);
    else
      u[i] = z > spec.profile_roughness_m ? log_law_speed(ustar, z, spec.profile_roughness_m) : 0.0;
  }
  return u;
}

}  // namespace windlog::wind

namespace windlog::wind {
namespace {

SynthesisError bad(SynthesisErrc code, const std::string& what) {
  return SynthesisError{code, what};
}

bool positive(double x) {
  return std::isfinite(x) && x > 0.0;
}

}  // namespace

Expected<void, SynthesisError> check_box_spec(const BoxSpec& s) {
  const bool horizontal = s.plane == BoxPlane::kHorizontal;
  if (s.n1 < 1 || s.n2 < 1 || s.n1 * s.n2 < 2)
    return unexpected(bad(SynthesisErrc::kInvalidLength, "the grid needs at least 2 points (got " +
                                                             std::to_string(s.n1) + "x" +
                                                             std::to_string(s.n2) + ")"));
  if (s.n1 > 4096 || s.n2 > 4096)
    return unexpected(
        bad(SynthesisErrc::kInvalidLength, "the grid is limited to 4096 points a side"));
  if ((horizontal || s.periodic_y) && s.n1 % 2 != 0 && s.n1 > 1)
    return unexpected(
        bad(SynthesisErrc::kInvalidLength,
            "a periodic axis needs an even number of points (y has " + std::to_string(s.n1) + ")"));
  if (horizontal && s.n2 % 2 != 0 && s.n2 > 1)
    return unexpected(
        bad(SynthesisErrc::kInvalidLength,
            "a periodic axis needs an even number of points (x has " + std::to_string(s.n2) + ")"));
  if (!positive(s.d1_m) || !positive(s.d2_m))
    return unexpected(bad(SynthesisErrc::kInvalidLength, "grid spacings must be > 0 m"));
  if (s.nt < 4 || s.nt % 2 != 0)
    return unexpected(
        bad(SynthesisErrc::kInvalidLength,
            "the box needs an even number of time steps >= 4 (got " + std::to_string(s.nt) + ")"));
  if (!positive(s.dt_s))
    return unexpected(bad(SynthesisErrc::kInvalidTimeStep, "dt must be > 0 s"));
  if (!positive(s.hub_height_m) || !positive(s.hub_speed_ms))
    return unexpected(
        bad(SynthesisErrc::kInvalidModel, "the hub height and hub speed must be > 0"));
  if (!horizontal && !positive(s.z_bottom_m))
    return unexpected(bad(SynthesisErrc::kInvalidModel,
                          "the grid's bottom row must be above the ground (z_bottom " +
                              std::to_string(s.z_bottom_m) + " m)"));
  if (s.components != 2 && s.components != 3)
    return unexpected(bad(SynthesisErrc::kInvalidModel, "a box has 2 or 3 components"));
  for (int c = 0; c < s.components; ++c) {
    if (!s.psd[c])
      return unexpected(bad(SynthesisErrc::kInvalidModel, "a component has no spectrum"));
    if (auto ok = check_coherence(s.coherence[c]); !ok) return ok;
  }
  if (s.profile == BoxProfile::kLog && !(s.profile_roughness_m > 0.0))
    return unexpected(bad(SynthesisErrc::kInvalidModel, "the log profile needs z0 > 0"));
  if (s.low_band) {
    if (s.low_band->index1 >= s.n1 || s.low_band->index2 >= s.n2)
      return unexpected(
          bad(SynthesisErrc::kInvalidLength, "the constrained point is off the grid"));
    if (!positive(s.low_band->cutoff_hz))
      return unexpected(bad(SynthesisErrc::kInvalidCutoff, "the low-band cut-off must be > 0 Hz"));
  }
  return {};
}

std::size_t box_memory_bytes(const BoxSpec& s) {
  const std::size_t box =
      static_cast<std::size_t>(s.components) * s.n1 * s.n2 * row_stride(s.nt) * sizeof(float);
  const bool horizontal = s.plane == BoxPlane::kHorizontal;
  const bool periodic = horizontal || s.periodic_y;
  const std::size_t torus = detail::BoxEmbedding::torus_size(s.n1, periodic) *
                            detail::BoxEmbedding::torus_size(s.n2, horizontal);
  // Per torus point: a chunk's normals and transforms (2 x 4 bins of complex floats) and its
  // scale tables (4 bins x 3 components of floats), under 128 bytes in all.
  constexpr std::size_t kBufferBytesPerTorusPoint = 128;
  // The exact bins' coherence matrix and its Cholesky factor, where generate_box() uses them.
  const std::size_t points = s.n1 * s.n2;
  const std::size_t dense =
      !periodic && points <= detail::kMaxExactPoints ? 2 * points * points * sizeof(double) : 0;
  return box + kBufferBytesPerTorusPoint * torus + dense;
}

}  // namespace windlog::wind
