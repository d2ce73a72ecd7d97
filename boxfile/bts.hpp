#pragma once
// TurbSim's binary full-field file (.bts), written and read as TurbSim writes it and OpenFAST's
// InflowWind (WindType = 3) reads it: little-endian, a raw stream without record markers, a
// 70-byte header, the description, then int16 (u, v, w) triples, one linear scale per component
// (docs/box-formats.md has the byte table).
//
// Box axes: axis 1 = y (ny points, index 0 at y = -W/2, y positive to the left looking
// downwind), axis 2 = z (nz rows, row 0 at z_bottom). The file's u is the total along-wind speed
// (mean_u_ms[iz] + fluctuation); v and w are fluctuations.

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "boxfile/atomic_output.hpp"
#include "wind/box.hpp"

namespace windlog::boxfile {

inline constexpr std::size_t kBtsHeaderBytes = 70;  // up to and including LenDesc
inline constexpr std::size_t kBtsMaxDescription = 512;
inline constexpr std::int16_t kBtsIdNonPeriodic = 7;
inline constexpr std::int16_t kBtsIdPeriodic = 8;

// stored = round(clamp(slope * value + offset, -32768, 32767)); value = (stored - offset) / slope.
struct BtsScaling {
  float slope = 1.0f;
  float offset = 0.0f;
};

// The header as stored (float32 fields as float), plus the description.
struct BtsHeader {
  std::int16_t id = kBtsIdNonPeriodic;
  std::int32_t nz = 0, ny = 0, n_tower = 0, nt = 0;
  float dz_m = 0, dy_m = 0, dt_s = 0;
  float u_hub_ms = 0, z_hub_m = 0, z_bottom_m = 0;
  std::array<BtsScaling, 3> scaling{};  // u, v, w
  std::string description;
  bool periodic() const { return id == kBtsIdPeriodic; }
};

struct BtsOptions {
  // Free text stored in the file (the caller names the generator, model, seed, clipped
  // variance). Sanitised: see sanitize_bts_description().
  std::string description;
};

struct BtsWriteSummary {
  BtsHeader header;                          // exactly as written
  std::array<double, 3> step_ms{};           // quantisation step per component, 1 / slope
  std::array<double, 3> min_ms{}, max_ms{};  // per component, over every point and step
  std::uint64_t bytes = 0;                   // file size
};

// Writes `box` to `path` through an AtomicOutput (no partial file on any failure; an existing
// file is replaced only on success). The box must be ok(), kVertical, 3 components, with n1,
// n2 and nt in 1 .. 2^31 - 1, mean_u_ms of n2 values, finite spacings > 0 (>= 0 along an axis
// of one point), dt > 0, and finite values: otherwise kInvalidArgument naming the field. kIo
// with the path and strerror if the file cannot be written. ID 8 when box.periodic_time.
BoxFileResult<BtsWriteSummary> write_bts(const std::string& path, const wind::Box& box,
                                         const BtsOptions& options = {});

struct BtsFile {
  BtsHeader header;
  // kVertical, 3 components, n1 = ny, n2 = nz, nt steps; d1 = dy, d2 = dz, dt, hub height and
  // speed, z_bottom from the header; periodic_time = (ID 8). u is decoded as stored, mean
  // included (the file cannot separate it), so mean_u_ms is all zeros.
  wind::Box box;
  std::uint64_t bytes = 0;  // file size
};

// Reads a .bts file. Tower points (n_tower > 0) are read past and only counted in the header.
// kIo for open/read failures; kFormat, with the cause, for a file shorter than a header, an ID
// other than 7 or 8, a count <= 0 (or n_tower < 0, LenDesc < 0), or a size differing from the
// one the header implies (both numbers stated); kIo if the box cannot be allocated.
BoxFileResult<BtsFile> read_bts(const std::string& path);

// Every header field by name (id, periodic, nz, ny, n_tower, nt, dz_m, dy_m, dt_s, u_hub_ms,
// z_hub_m, z_bottom_m, description, scaling {u, v, w: {slope, offset}}), per-component
// statistics over every grid point and step {u, v, w: {mean, sigma, min, max}} (sigma the
// population one; u with box.mean_u_ms added, which is zero for a box read_bts returned), and
// the hub point: the grid point nearest y = 0, z = z_hub (ties to the higher index) with its
// indices, position and per-component mean and sigma. Header floats appear as their shortest
// decimals (0.05, not 0.0500000007), which read back as the same float32. This is what
// `windlog box --read FILE.bts --json` prints; it does not throw.
nlohmann::json bts_summary_json(const BtsHeader& header, const wind::Box& box);

// Printable ASCII only (other bytes become '?', tabs and line breaks a space), at most
// max_bytes bytes.
std::string sanitize_bts_description(std::string_view text,
                                     std::size_t max_bytes = kBtsMaxDescription);

// TurbSim's scaling of a component spanning [min, max]: slope = 65535 / (max - min) and
// offset = -32768 - slope min, both rounded to float32 as stored; slope = 1 when max == min,
// and when the range is too small for float32 scaling at the values' magnitude
// (slope max(|min|, |max|) > 2^30) or the slope would overflow a float.
BtsScaling bts_scaling(double min, double max);

// The largest double below 0.5: x + copysign(it, x) truncated toward zero is x rounded to the
// nearest integer with ties away from zero (Fortran's NINT), with no double-rounding error at
// x = 0.49999999999999994 as x + 0.5 would have.
inline constexpr double kBtsHalfBelow = 0.49999999999999994;

// The stored value of `value`: slope value + offset clamped to -32768 .. 32767 (NaN to the
// minimum), then rounded to the nearest integer, ties away from zero.
inline std::int16_t bts_quantise(double value, BtsScaling s) {
  double x = static_cast<double>(s.slope) * value + static_cast<double>(s.offset);
  x = !(x >= -32768.0) ? -32768.0 : (x > 32767.0 ? 32767.0 : x);
  return static_cast<std::int16_t>(x + std::copysign(kBtsHalfBelow, x));
}

inline double bts_decode(std::int16_t stored, BtsScaling s) {
  return (static_cast<double>(stored) - static_cast<double>(s.offset)) /
         static_cast<double>(s.slope);
}

}  // namespace windlog::boxfile
