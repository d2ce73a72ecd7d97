#include "boxfile/bts.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>

// bts_summary_json (declared in bts.hpp): the statistics `windlog box --read FILE.bts --json`
// prints, kept apart from the reader and writer.

namespace windlog::boxfile {
namespace {

using wind::Box;

// The float as its shortest decimal, so that JSON shows 0.05 and not 0.05000000074505806.
double shortest(float value) {
  char buf[32];
  const auto end = std::to_chars(buf, buf + sizeof buf, value).ptr;
  double out = static_cast<double>(value);
  std::from_chars(buf, end, out);
  return out;
}

// Mean, population sigma and extremes, accumulated about a shift (the first value) so that a
// large mean (u) does not cancel the variance's digits away.
struct Moments {
  double shift = 0.0, sum = 0.0, sum2 = 0.0;
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
  std::uint64_t n = 0;

  void add_series(const float* s, std::size_t nt, double mean) {
    if (n == 0 && nt > 0) shift = mean + static_cast<double>(s[0]);
    double a = 0.0, a2 = 0.0;
    for (std::size_t t = 0; t < nt; ++t) {
      const double v = mean + static_cast<double>(s[t]);
      const double d = v - shift;
      a += d;
      a2 += d * d;
      min = std::min(min, v);
      max = std::max(max, v);
    }
    sum += a;
    sum2 += a2;
    n += nt;
  }
  double mean() const { return n ? shift + sum / static_cast<double>(n) : 0.0; }
  double sigma() const {
    if (n == 0) return 0.0;
    const double m = sum / static_cast<double>(n);
    return std::sqrt(std::max(0.0, sum2 / static_cast<double>(n) - m * m));
  }
};

constexpr const char* kComponentNames[3] = {"u", "v", "w"};

}  // namespace

nlohmann::json bts_summary_json(const BtsHeader& header, const Box& box) {
  using nlohmann::json;
  json out;
  out["id"] = header.id;
  out["periodic"] = header.periodic();
  out["nz"] = header.nz;
  out["ny"] = header.ny;
  out["n_tower"] = header.n_tower;
  out["nt"] = header.nt;
  out["dz_m"] = shortest(header.dz_m);
  out["dy_m"] = shortest(header.dy_m);
  out["dt_s"] = shortest(header.dt_s);
  out["u_hub_ms"] = shortest(header.u_hub_ms);
  out["z_hub_m"] = shortest(header.z_hub_m);
  out["z_bottom_m"] = shortest(header.z_bottom_m);
  out["description"] = sanitize_bts_description(header.description, header.description.size());
  json scaling = json::object();
  for (std::size_t c = 0; c < 3; ++c)
    scaling[kComponentNames[c]] = {{"slope", shortest(header.scaling[c].slope)},
                                   {"offset", shortest(header.scaling[c].offset)}};
  out["scaling"] = scaling;
  if (!box.ok() || box.n1 == 0 || box.n2 == 0) return out;

  const int components = std::min(box.components, 3);
  const bool has_mean = box.mean_u_ms.size() == box.n2;
  const auto mean_of = [&](int c, std::size_t iz) {
    return c == 0 && has_mean ? box.mean_u_ms[iz] : 0.0;
  };
  json stats = json::object();
  for (int c = 0; c < components; ++c) {
    Moments m;
    for (std::size_t iz = 0; iz < box.n2; ++iz)
      for (std::size_t iy = 0; iy < box.n1; ++iy)
        m.add_series(box.series(c, iy, iz), box.nt, mean_of(c, iz));
    stats[kComponentNames[c]] = {
        {"mean", m.mean()}, {"sigma", m.sigma()}, {"min", m.min}, {"max", m.max}};
  }
  out["statistics"] = stats;

  // y_i = (i - (ny - 1) / 2) dy, so i = ny / 2 is nearest y = 0 (the higher of two for even ny).
  const std::size_t iy = box.n1 / 2;
  std::size_t iz = 0;
  if (box.n2 > 1 && box.d2_m > 0.0) {
    const double x = std::floor((box.hub_height_m - box.z_bottom_m) / box.d2_m + 0.5);
    iz = x <= 0.0 ? 0 : std::min(box.n2 - 1, static_cast<std::size_t>(x));
  }
  json hub = {{"iy", iy},
              {"iz", iz},
              {"y_m", (static_cast<double>(iy) - static_cast<double>(box.n1 - 1) / 2.0) * box.d1_m},
              {"z_m", box.height_m(iz)}};
  for (int c = 0; c < components; ++c) {
    Moments m;
    m.add_series(box.series(c, iy, iz), box.nt, mean_of(c, iz));
    hub[kComponentNames[c]] = {{"mean", m.mean()}, {"sigma", m.sigma()}};
  }
  out["hub"] = hub;
  return out;
}

}  // namespace windlog::boxfile
