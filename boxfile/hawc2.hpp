#pragma once
// HAWC2 / Mann-box turbulence files, as HAWC2's mann block and OpenFAST's InflowWind
// (WindType = 5) read them: three headerless little-endian float32 files PATH_u.bin, PATH_v.bin,
// PATH_w.bin, each nx planes of ny x nz values. Per file x is slowest (plane ix = time step ix:
// plane 0 is the first to reach the rotor), then y from +y to -y (box axis-1 index ny - 1
// first: y is positive to the left looking downwind, and the readers take the first y as +y),
// then z from bottom to top fastest. Values are fluctuations only (u - U(z), v, w as the box
// holds them): both readers add the mean profile themselves.
//
// Beside them: PATH_hawc2.json (dimensions, spacings, reference height, sigmas, axis order, file
// names), PATH_hawc2.htc (a HAWC2 `begin mann; ... end mann;` block) and PATH_inflowwind.dat
// (the lines of an InflowWind HAWC section). All six are written through one AtomicOutput:
// every one of them, or none.

#include <array>
#include <cstdint>
#include <string>

#include "boxfile/atomic_output.hpp"
#include "wind/box.hpp"

namespace windlog::boxfile {

struct Hawc2Options {
  double alpha = 0.2;         // PLExp_HAWC: the power law InflowWind re-adds the mean with
  double roughness_m = 0.03;  // Z0 (InflowWind reads it only for its log profile)
};

// The six names for a prefix: "<prefix>_u.bin", ..., "<prefix>_hawc2.json",
// "<prefix>_hawc2.htc", "<prefix>_inflowwind.dat".
struct Hawc2Names {
  std::string u, v, w, json, htc, inflowwind;
};
Hawc2Names hawc2_names(const std::string& prefix);

struct Hawc2Summary {
  Hawc2Names files;
  std::size_t nx = 0, ny = 0, nz = 0;
  double dx_m = 0.0;          // hub_speed_ms * dt_s (frozen turbulence at the hub speed)
  double ref_height_m = 0.0;  // the grid's vertical centre, z_bottom + dz (nz - 1) / 2
  // U at ref_height_m on the power law through (hub_height_m, hub_speed_ms) with the option's
  // alpha, so that InflowWind's profile URef (z / RefHt)^alpha passes through the hub speed.
  double u_ref_ms = 0.0;
  std::array<double, 3> sigma_ms{};  // population sigma of u, v, w over every point and step
  std::uint64_t bytes = 0;           // the three binaries together
};

// Writes `box` (ok(), kVertical, 3 components, n1, n2, nt >= 1, hub_speed_ms and dt_s finite
// and > 0, finite spacings and values; otherwise kInvalidArgument naming the field) as the six
// files of `prefix`. kIo naming the file on any write failure, and then nothing is left behind.
BoxFileResult<Hawc2Summary> write_hawc2(const std::string& prefix, const wind::Box& box,
                                        const Hawc2Options& options = {});

// Reads back what write_hawc2 wrote (the JSON for the dimensions, then the three binaries) into
// a kVertical box in the box's own orientation (axis-1 index 0 at -y again): d1 = dy, d2 = dz,
// hub speed, hub height, z_bottom and periodic_time from the JSON, dt = dx / hub speed;
// mean_u_ms is zero (the files hold fluctuations). kFormat for a missing or bad key or a binary
// of the wrong size, kIo for a file that cannot be read.
BoxFileResult<wind::Box> read_hawc2(const std::string& prefix);

}  // namespace windlog::boxfile
