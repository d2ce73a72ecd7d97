#pragma once
// Turbulence boxes: u, v and w on a regular 2-D grid of points, each a periodic time series, with
// a cross-spectrum S_c(n) coh_c(r, n) between two points a distance r apart (docs/boxes.md).
//
// The grid is either a vertical y-z plane across the wind (a box for OpenFAST, FAST.Farm or
// HAWC2) or a horizontal x-y plane at one height, periodic along both axes (an engine texture
// that tiles). Coherence depends only on r = |p - p'| at a given frequency, so its covariance
// is block-Toeplitz on the grid and the generator embeds it in a torus of P1 x P2 points and
// diagonalises it with one 2-D FFT per frequency (wind/box_embedding.hpp). Every component is
// generated the same way; a component whose coherence is kNone gets independent points.
//
// Values are fluctuations only (zero mean at every point); the mean profile is kept beside them
// (mean_u_ms per row), and each writer adds it or not as its format requires.

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/expected.hpp"
#include "wind/coherence.hpp"
#include "wind/fftw.hpp"
#include "wind/synthesis_error.hpp"

namespace windlog::wind {

inline constexpr int kBoxComponents = 3;  // u (along the wind), v (lateral), w (up)

enum class BoxPlane {
  kVertical,    // axis 1 = y (lateral), axis 2 = z (up); y periodic or not, z never
  kHorizontal,  // axis 1 = y (lateral), axis 2 = x (downwind), both periodic: a texture
};

// The mean-wind profile of a vertical box: U(z) = U_hub (z / z_hub)^alpha (Eq. 1) or
// U(z) = (u*/k) ln(z / z0) (Eq. 2) with u* fixed by U(z_hub) = U_hub.
enum class BoxProfile { kPower, kLog };

// The low band a measured series imposes on one point (the hub point for a session box):
// `series` is the zero-mean low-passed measured series on the box's time grid (nt values,
// wind/lowband.hpp's measured_low_band with the cosine half-octave crossover at cutoff_hz).
struct BoxLowBand {
  std::vector<double> series;
  double cutoff_hz = 0.0;
  std::size_t index1 = 0, index2 = 0;  // the constrained point (axis 1, axis 2)
};

struct BoxSpec {
  BoxPlane plane = BoxPlane::kVertical;
  std::size_t n1 = 0, n2 = 0;     // points along axis 1 (y) and axis 2 (z, or x for kHorizontal)
  double d1_m = 0.0, d2_m = 0.0;  // spacings
  bool periodic_y = false;        // kVertical only: the lateral axis wraps (kHorizontal: always)
  std::size_t nt = 0;             // time steps, even >= 4
  double dt_s = 0.0;
  double hub_height_m = 0.0;  // the plane's height for kHorizontal
  double hub_speed_ms = 0.0;  // U at the hub: the coherence's U and the profile's anchor
  double z_bottom_m = 0.0;    // kVertical: height of row 0
  BoxProfile profile = BoxProfile::kPower;
  double profile_alpha = 0.2;         // Eq. 1 exponent
  double profile_roughness_m = 0.03;  // Eq. 2 z0
  // One-sided PSD S_c(n) in m^2 s^-2 Hz^-1 of u, v, w: the same at every point.
  std::array<std::function<double(double)>, kBoxComponents> psd;
  // Coherence per component; v and w use the model's component-1 (v) decay.
  std::array<CoherenceModel, kBoxComponents> coherence{};
  int components = kBoxComponents;     // 3, or 2 (u and v only: textures)
  std::optional<BoxLowBand> low_band;  // u only
};

// kInvalidLength / kInvalidTimeStep / kInvalidModel naming the field and its value.
Expected<void, SynthesisError> check_box_spec(const BoxSpec& spec);

// The memory generate_box() needs for `spec`, in bytes (the box itself plus working buffers).
std::size_t box_memory_bytes(const BoxSpec& spec);

// How the coherence was embedded, per component.
struct BoxEmbeddingReport {
  std::size_t torus1 = 0, torus2 = 0;  // P1 x P2
  // Variance lost to clipped negative eigenvalues over the variance, weighted over frequency by
  // the spectrum: sum_k S_k (sum of |negative lambda|) / sum_k S_k (sum of lambda).
  double clipped_fraction = 0.0;
  std::size_t clipped = 0;  // bins with a negative eigenvalue set to 0
};

// A generated box. Series are point-major: series(c, i1, i2) is nt floats (the fluctuation of
// component c at point (i1, i2)); rows of points run along axis 1 fastest.
class Box {
 public:
  Box() = default;
  // A zeroed box (for tests and readers); data() is nullptr if the allocation failed.
  Box(BoxPlane plane, std::size_t n1, std::size_t n2, std::size_t nt, int components);

  BoxPlane plane = BoxPlane::kVertical;
  std::size_t n1 = 0, n2 = 0, nt = 0;
  int components = kBoxComponents;
  double d1_m = 0.0, d2_m = 0.0, dt_s = 0.0;
  double hub_height_m = 0.0, hub_speed_ms = 0.0, z_bottom_m = 0.0;
  bool periodic_time = true;      // inverse-FFT synthesis: step nt follows step nt - 1 as step 0
  std::vector<double> mean_u_ms;  // U at each axis-2 row (kVertical), or n2 copies of U (texture)
  std::array<BoxEmbeddingReport, kBoxComponents> embedding{};

  bool ok() const { return data_.data() != nullptr; }
  std::size_t stride() const { return stride_; }  // floats between two points' series
  float* series(int c, std::size_t i1, std::size_t i2) {
    return data_.data() + ((static_cast<std::size_t>(c) * n2 + i2) * n1 + i1) * stride_;
  }
  const float* series(int c, std::size_t i1, std::size_t i2) const {
    return data_.data() + ((static_cast<std::size_t>(c) * n2 + i2) * n1 + i1) * stride_;
  }
  // Height of axis-2 row i2 (kVertical).
  double height_m(std::size_t i2) const { return z_bottom_m + d2_m * static_cast<double>(i2); }

 private:
  std::size_t stride_ = 0;  // >= nt + 2, a multiple of 16 floats (64-byte rows)
  FftwBuffer<float> data_;
};

// Progress: the fraction done, 0 .. 1, called at most a few hundred times.
using BoxProgress = std::function<void(double)>;

// The box of `spec` from seed `seed` (the same spec and seed give the same box). Fails on an
// invalid spec, or kInvalidLength naming the bytes when memory cannot be allocated.
Expected<Box, SynthesisError> generate_box(const BoxSpec& spec, std::uint64_t seed,
                                           const BoxProgress& progress = {});

// Mean profile values for the rows of a vertical spec (U at each row height), and for a
// horizontal one n2 copies of hub_speed_ms.
std::vector<double> box_mean_profile(const BoxSpec& spec);

}  // namespace windlog::wind
