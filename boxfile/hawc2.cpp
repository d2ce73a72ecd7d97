#include "boxfile/hawc2.hpp"

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

namespace windlog::boxfile {
namespace {

using nlohmann::json;
using wind::Box;

constexpr const char* kComponentNames[3] = {"u", "v", "w"};

// Twelve significant digits: far finer than any spacing or speed needs, and 11.4 * 0.05 prints
// as 0.57 rather than as the double's 0.5700000000000001.
std::string num(double value) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.12g", value);
  return buf;
}

std::string base_name(const std::string& path) {
  return std::filesystem::path(path).filename().string();
}

void to_little_endian(float* values, std::size_t n) {
  if constexpr (std::endian::native == std::endian::big) {
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t u;
      std::memcpy(&u, &values[i], 4);
      u = (u >> 24) | ((u >> 8) & 0xff00u) | ((u << 8) & 0xff0000u) | (u << 24);
      std::memcpy(&values[i], &u, 4);
    }
  } else {
    (void)values, (void)n;
  }
}

BoxFileResult<void> check_box(const std::string& prefix, const Box& box) {
  const auto bad = [&](const std::string& what) {
    return boxfile_error(BoxFileErrc::kInvalidArgument,
                         prefix + ": cannot write HAWC2 files: " + what);
  };
  if (!box.ok()) return bad("the box holds no data");
  if (box.plane != wind::BoxPlane::kVertical)
    return bad("the box is a horizontal plane; a Mann box is a vertical y-z plane over time");
  if (box.components != 3)
    return bad("the box has " + std::to_string(box.components) + " components, HAWC2 needs 3");
  if (box.n1 < 1 || box.n2 < 1 || box.nt < 1) return bad("the box is empty");
  if (!(std::isfinite(box.hub_speed_ms) && box.hub_speed_ms > 0.0))
    return bad("hub speed " + std::to_string(box.hub_speed_ms) +
               " m/s (dx = U dt needs a finite U > 0)");
  if (!(std::isfinite(box.dt_s) && box.dt_s > 0.0))
    return bad("dt = " + std::to_string(box.dt_s) + " s (must be finite and > 0)");
  if (!std::isfinite(box.d1_m) || !std::isfinite(box.d2_m) || box.d1_m < 0.0 || box.d2_m < 0.0 ||
      !std::isfinite(box.z_bottom_m) || !std::isfinite(box.hub_height_m))
    return bad("spacings, z_bottom and hub height must be finite (spacings >= 0)");
  return {};
}

// Population sigma of one component over every point and step; NaN if a value is not finite.
// Four independent accumulators per sum, so that the compiler can vectorise the loop.
double component_sigma(const Box& box, int c) {
  constexpr std::size_t kLanes = 4;
  double sum[kLanes] = {}, sum2[kLanes] = {};
  for (std::size_t iz = 0; iz < box.n2; ++iz)
    for (std::size_t iy = 0; iy < box.n1; ++iy) {
      const float* s = box.series(c, iy, iz);
      std::size_t t = 0;
      for (; t + kLanes <= box.nt; t += kLanes)
        for (std::size_t j = 0; j < kLanes; ++j) {
          const double v = static_cast<double>(s[t + j]);
          sum[j] += v;
          sum2[j] += v * v;
        }
      for (; t < box.nt; ++t) {
        const double v = static_cast<double>(s[t]);
        sum[0] += v;
        sum2[0] += v * v;
      }
    }
  const double n = static_cast<double>(box.n1 * box.n2 * box.nt);
  const double mean = (sum[0] + sum[1] + sum[2] + sum[3]) / n;
  const double mean2 = (sum2[0] + sum2[1] + sum2[2] + sum2[3]) / n;
  if (!std::isfinite(mean2)) return std::numeric_limits<double>::quiet_NaN();
  return std::sqrt(std::max(0.0, mean2 - mean * mean));
}

// One component's file: planes of ny x nz, y reversed, one block of time steps at a time.
BoxFileResult<void> write_component(AtomicFile& file, const Box& box, int c) {
  const std::size_t ny = box.n1, nz = box.n2, plane = ny * nz;
  const std::size_t by_size = (std::size_t{1} << 20) / (plane * sizeof(float) + 1);
  const std::size_t block = std::min(box.nt, std::clamp<std::size_t>(by_size, 16, 256));
  std::vector<float> buf(block * plane);
  for (std::size_t t0 = 0; t0 < box.nt; t0 += block) {
    const std::size_t nb = std::min(block, box.nt - t0);
    for (std::size_t jy = 0; jy < ny; ++jy)
      for (std::size_t kz = 0; kz < nz; ++kz) {
        const float* src = box.series(c, ny - 1 - jy, kz) + t0;
        float* dst = buf.data() + jy * nz + kz;
        for (std::size_t b = 0; b < nb; ++b) dst[b * plane] = src[b];
      }
    to_little_endian(buf.data(), nb * plane);
    WINDLOG_TRY(file.write(buf.data(), nb * plane * sizeof(float)));
  }
  return {};
}

std::string htc_text(const Hawc2Names& names, const Hawc2Summary& s, const Box& box) {
  std::ostringstream o;
  o << "; HAWC2 turbulence box written by windlogd: put this block in the wind block, with\n"
    << "; turb_format 1; there. The files hold fluctuations only (HAWC2 adds the mean wind,\n"
    << "; wsp and shear_format, itself); sigma u, v, w = " << num(s.sigma_ms[0]) << ", "
    << num(s.sigma_ms[1]) << ", " << num(s.sigma_ms[2]) << " m/s.\n"
    << "begin mann;\n"
    << "  filename_u ./" << base_name(names.u) << ";\n"
    << "  filename_v ./" << base_name(names.v) << ";\n"
    << "  filename_w ./" << base_name(names.w) << ";\n"
    << "  box_dim_u " << s.nx << " " << num(s.dx_m) << ";  x: planes, U dt (m)\n"
    << "  box_dim_v " << s.ny << " " << num(box.d1_m) << ";  y: points, dy (m)\n"
    << "  box_dim_w " << s.nz << " " << num(box.d2_m) << ";  z: points, dz (m)\n"
    << "  dont_scale 1;  the box keeps the variance it was generated with\n"
    << "end mann;\n";
  return o.str();
}

std::string inflowwind_text(const Hawc2Names& names, const Hawc2Summary& s, const Box& box,
                            const Hawc2Options& options) {
  std::ostringstream o;
  const auto line = [&](const std::string& value, const char* key, const char* what) {
    std::string v = value;
    v.resize(std::max<std::size_t>(v.size() + 1, 15), ' ');
    std::string k = key;
    k.resize(std::max<std::size_t>(k.size() + 1, 15), ' ');
    o << v << k << "- " << what << "\n";
  };
  const auto quoted = [](const std::string& p) {
    std::string q(1, '"');
    q += base_name(p);
    q += '"';
    return q;
  };
  o << "================== Parameters for HAWC-format binary files  [Only used with WindType = "
       "5] =====================\n";
  line(quoted(names.u), "FileName_u", "u fluctuations, float32 (relative to this file)");
  line(quoted(names.v), "FileName_v", "v fluctuations, float32");
  line(quoted(names.w), "FileName_w", "w fluctuations, float32");
  line(std::to_string(s.nx), "nx", "planes along x (time steps)");
  line(std::to_string(s.ny), "ny", "points along y");
  line(std::to_string(s.nz), "nz", "points along z");
  line(num(s.dx_m), "dx", "x spacing = hub speed * dt (m)");
  line(num(box.d1_m), "dy", "y spacing (m)");
  line(num(box.d2_m), "dz", "z spacing (m)");
  line(num(s.ref_height_m), "RefHt_HAWC", "height of the grid's vertical centre (m)");
  o << "  -------------   Scaling parameters for turbulence   "
       "---------------------------------------------------------\n";
  line("0", "ScaleMethod", "no scaling: the box has its own variance");
  for (const char* key : {"SFx", "SFy", "SFz"}) line("1", key, "scale factor (unused)");
  const char* sigma_keys[3] = {"SigmaFx", "SigmaFy", "SigmaFz"};
  for (std::size_t c = 0; c < 3; ++c)
    line(num(s.sigma_ms[c]), sigma_keys[c], "the box's sigma (m/s), for reference (unused)");
  o << "  -------------   Mean wind profile parameters (added to HAWC-format files)   "
       "---------------------------------\n";
  line(num(s.u_ref_ms), "URef", "mean u at RefHt_HAWC (m/s)");
  line("2", "WindProfile", "power law");
  line(num(options.alpha), "PLExp_HAWC", "power-law exponent (-)");
  line(num(options.roughness_m), "Z0", "roughness length (m), log profile only");
  line("0", "XOffset", "no shift of the box along x (m)");
  return o.str();
}

json summary_json(const Hawc2Names& names, const Hawc2Summary& s, const Box& box,
                  const Hawc2Options& options) {
  const std::string dims =
      std::to_string(s.nx) + "x" + std::to_string(s.ny) + "x" + std::to_string(s.nz);
  std::string root = base_name(names.u);
  root.resize(root.size() - 6);  // drop "_u.bin"
  return json{
      {"format", "windlog-hawc2-box"},
      {"version", 1},
      {"nx", s.nx},
      {"ny", s.ny},
      {"nz", s.nz},
      {"dims", {s.nx, s.ny, s.nz}},
      {"dx_m", s.dx_m},
      {"dy_m", box.d1_m},
      {"dz_m", box.d2_m},
      {"dt_s", box.dt_s},
      {"u_ref_ms", s.u_ref_ms},
      {"ref_height_m", s.ref_height_m},
      {"hub_speed_ms", box.hub_speed_ms},
      {"hub_height_m", box.hub_height_m},
      {"z_bottom_m", box.z_bottom_m},
      {"alpha", options.alpha},
      {"periodic_x", box.periodic_time},
      {"sigma_ms", {{"u", s.sigma_ms[0]}, {"v", s.sigma_ms[1]}, {"w", s.sigma_ms[2]}}},
      {"values", "float32 little-endian, fluctuations only (m/s): add the mean profile"},
      {"axis_order",
       "per file: x slowest (plane ix = time step ix, plane 0 reaches the rotor first), then y "
       "from +y to -y (y positive to the left looking downwind), then z from bottom to top "
       "fastest; value index (ix * ny + jy) * nz + kz"},
      {"files",
       {{"u", base_name(names.u)},
        {"v", base_name(names.v)},
        {"w", base_name(names.w)},
        {"htc", base_name(names.htc)},
        {"inflowwind", base_name(names.inflowwind)}}},
      {"dims_in_name",
       {{"u", root + "_" + dims + ".u"},
        {"v", root + "_" + dims + ".v"},
        {"w", root + "_" + dims + ".w"}}},
  };
}

}  // namespace

Hawc2Names hawc2_names(const std::string& prefix) {
  return {prefix + "_u.bin",      prefix + "_v.bin",     prefix + "_w.bin",
          prefix + "_hawc2.json", prefix + "_hawc2.htc", prefix + "_inflowwind.dat"};
}

BoxFileResult<Hawc2Summary> write_hawc2(const std::string& prefix, const Box& box,
                                        const Hawc2Options& options) {
  if (base_name(prefix).empty())
    return boxfile_error(BoxFileErrc::kInvalidArgument,
                         "'" + prefix + "': the HAWC2 prefix needs a file name part");
  WINDLOG_TRY(check_box(prefix, box));
  if (!std::isfinite(options.alpha) || !std::isfinite(options.roughness_m))
    return boxfile_error(BoxFileErrc::kInvalidArgument,
                         prefix + ": cannot write HAWC2 files: alpha and Z0 must be finite");
  Hawc2Summary s;
  s.files = hawc2_names(prefix);
  s.nx = box.nt;
  s.ny = box.n1;
  s.nz = box.n2;
  s.dx_m = box.hub_speed_ms * box.dt_s;
  s.ref_height_m = box.z_bottom_m + box.d2_m * static_cast<double>(box.n2 - 1) / 2.0;
  s.u_ref_ms = box.hub_speed_ms;
  if (box.hub_height_m > 0.0 && s.ref_height_m > 0.0)
    s.u_ref_ms = box.hub_speed_ms * std::pow(s.ref_height_m / box.hub_height_m, options.alpha);
  for (int c = 0; c < 3; ++c) {
    s.sigma_ms[static_cast<std::size_t>(c)] = component_sigma(box, c);
    if (!std::isfinite(s.sigma_ms[static_cast<std::size_t>(c)]))
      return boxfile_error(BoxFileErrc::kInvalidArgument,
                           prefix + ": cannot write HAWC2 files: the " + kComponentNames[c] +
                               " component holds a NaN or infinite value");
  }

  AtomicOutput out;
  const std::string* bins[3] = {&s.files.u, &s.files.v, &s.files.w};
  for (int c = 0; c < 3; ++c) {
    auto file = out.create(*bins[c]);
    WINDLOG_TRY(file);
    WINDLOG_TRY(write_component(**file, box, c));
    s.bytes += (*file)->bytes();
  }
  const std::pair<const std::string*, std::string> texts[] = {
      {&s.files.json,
       summary_json(s.files, s, box, options).dump(2, ' ', false, json::error_handler_t::replace) +
           "\n"},
      {&s.files.htc, htc_text(s.files, s, box)},
      {&s.files.inflowwind, inflowwind_text(s.files, s, box, options)},
  };
  for (const auto& [path, text] : texts) {
    auto file = out.create(*path);
    WINDLOG_TRY(file);
    WINDLOG_TRY((*file)->write(text));
  }
  WINDLOG_TRY(out.commit());
  return s;
}

BoxFileResult<Box> read_hawc2(const std::string& prefix) {
  const Hawc2Names names = hawc2_names(prefix);
  std::ifstream in(names.json, std::ios::binary);
  if (!in) return io_error(names.json, "cannot open", errno);
  std::stringstream text;
  text << in.rdbuf();
  const json j = json::parse(text.str(), nullptr, false);
  const auto number = [&](const char* key, double& out) {
    if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return false;
    out = j[key].get<double>();
    return true;
  };
  double nx = 0, ny = 0, nz = 0, dy = 0, dz = 0, dx = 0, u_ref = 0, z_bottom = 0, hub = 0;
  if (!number("nx", nx) || !number("ny", ny) || !number("nz", nz) || !number("dx_m", dx) ||
      !number("dy_m", dy) || !number("dz_m", dz) || !number("hub_speed_ms", u_ref) ||
      !number("z_bottom_m", z_bottom) || !number("hub_height_m", hub) || nx < 1 || ny < 1 ||
      nz < 1 || u_ref <= 0.0)
    return boxfile_error(BoxFileErrc::kFormat,
                         names.json + ": not a windlog HAWC2 summary (a key is missing or bad)");
  Box box(wind::BoxPlane::kVertical, static_cast<std::size_t>(ny), static_cast<std::size_t>(nz),
          static_cast<std::size_t>(nx), 3);
  if (!box.ok()) return boxfile_error(BoxFileErrc::kIo, prefix + ": cannot allocate the box");
  box.d1_m = dy;
  box.d2_m = dz;
  box.dt_s = dx / u_ref;
  box.hub_speed_ms = u_ref;
  box.hub_height_m = hub;
  box.z_bottom_m = z_bottom;
  box.periodic_time =
      !j.contains("periodic_x") || !j["periodic_x"].is_boolean() || j["periodic_x"].get<bool>();
  box.mean_u_ms.assign(box.n2, 0.0);

  const std::size_t plane = box.n1 * box.n2, count = plane * box.nt;
  const std::string* bins[3] = {&names.u, &names.v, &names.w};
  std::vector<float> values(count);
  for (int c = 0; c < 3; ++c) {
    const std::string& path = *bins[c];
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    if (ec) return io_error(path, "cannot stat", ec.value());
    if (size != count * sizeof(float))
      return boxfile_error(BoxFileErrc::kFormat, path + ": " + std::to_string(size) +
                                                     " bytes, the summary's nx ny nz imply " +
                                                     std::to_string(count * sizeof(float)));
    std::ifstream bin(path, std::ios::binary);
    if (!bin.read(reinterpret_cast<char*>(values.data()),
                  static_cast<std::streamsize>(count * sizeof(float))))
      return io_error(path, "cannot read", errno);
    to_little_endian(values.data(), count);  // its own inverse
    for (std::size_t jy = 0; jy < box.n1; ++jy)
      for (std::size_t kz = 0; kz < box.n2; ++kz) {
        float* dst = box.series(c, box.n1 - 1 - jy, kz);
        for (std::size_t ix = 0; ix < box.nt; ++ix) dst[ix] = values[ix * plane + jy * box.n2 + kz];
      }
  }
  return box;
}

}  // namespace windlog::boxfile
