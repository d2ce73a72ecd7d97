#include "boxfile/bts.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include "boxfile/series_extremes.hpp"

namespace windlog::boxfile {
namespace {

using detail::Extremes;
using detail::series_extremes;
using wind::Box;

// Little-endian encoding, whatever the host's order.
template <class T>
void put_le(std::string& out, T value) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + sizeof(T));
  out.append(reinterpret_cast<const char*>(b), sizeof(T));
}

template <class T>
T get_le(const unsigned char* p) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + sizeof(T));
  T value;
  std::memcpy(&value, b, sizeof(T));
  return value;
}

void to_little_endian(std::int16_t* values, std::size_t n) {
  if constexpr (std::endian::native == std::endian::big) {
    for (std::size_t i = 0; i < n; ++i) {
      const auto u = static_cast<std::uint16_t>(values[i]);
      values[i] = static_cast<std::int16_t>(static_cast<std::uint16_t>((u >> 8) | (u << 8)));
    }
  } else {
    (void)values, (void)n;
  }
}

std::string printable(std::string_view text, std::size_t max_bytes) {
  std::string out;
  out.reserve(std::min(text.size(), max_bytes));
  for (const char ch : text) {
    if (out.size() == max_bytes) break;
    const auto c = static_cast<unsigned char>(ch);
    if (c == '\t' || c == '\n' || c == '\r')
      out += ' ';
    else
      out += (c >= 0x20 && c <= 0x7e) ? ch : '?';
  }
  return out;
}

BoxFileResult<void> check_box(const std::string& path, const Box& box) {
  const auto bad = [&](const std::string& what) {
    return boxfile_error(BoxFileErrc::kInvalidArgument, path + ": cannot write a .bts: " + what);
  };
  constexpr auto kMax = static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max());
  if (!box.ok()) return bad("the box holds no data");
  if (box.plane != wind::BoxPlane::kVertical)
    return bad("the box is a horizontal plane; a .bts holds a vertical y-z plane");
  if (box.components != 3)
    return bad("the box has " + std::to_string(box.components) + " components, a .bts needs 3");
  if (box.n1 < 1 || box.n1 > kMax || box.n2 < 1 || box.n2 > kMax || box.nt < 1 || box.nt > kMax)
    return bad("ny = " + std::to_string(box.n1) + ", nz = " + std::to_string(box.n2) +
               ", nt = " + std::to_string(box.nt) + " (each must be 1 .. 2^31 - 1)");
  if (box.mean_u_ms.size() != box.n2)
    return bad("mean_u_ms has " + std::to_string(box.mean_u_ms.size()) + " values for " +
               std::to_string(box.n2) + " rows");
  const auto spacing_ok = [](double d, std::size_t n) {
    return std::isfinite(d) && (n == 1 ? d >= 0.0 : d > 0.0);
  };
  if (!spacing_ok(box.d1_m, box.n1) || !spacing_ok(box.d2_m, box.n2))
    return bad("dy = " + std::to_string(box.d1_m) + " m, dz = " + std::to_string(box.d2_m) +
               " m (must be finite and > 0)");
  if (!(std::isfinite(box.dt_s) && box.dt_s > 0.0))
    return bad("dt = " + std::to_string(box.dt_s) + " s (must be finite and > 0)");
  if (!std::isfinite(box.hub_height_m) || !std::isfinite(box.hub_speed_ms) ||
      !std::isfinite(box.z_bottom_m))
    return bad("hub height, hub speed and z_bottom must be finite");
  return {};
}

struct Range {
  double min = 0.0, max = 0.0;
};

// Per component over every point and step, u with the mean profile added; false if a value is
// not finite.
bool component_ranges(const Box& box, std::array<Range, 3>& out) {
  for (int c = 0; c < 3; ++c) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t iz = 0; iz < box.n2; ++iz) {
      const double mean = c == 0 ? box.mean_u_ms[iz] : 0.0;
      for (std::size_t iy = 0; iy < box.n1; ++iy) {
        const Extremes e = series_extremes(box.series(c, iy, iz), box.nt);
        if (!e.finite) return false;
        // Adding the row's mean is monotonic, so the extremes of the sums are these two.
        lo = std::min(lo, mean + static_cast<double>(e.lo));
        hi = std::max(hi, mean + static_cast<double>(e.hi));
      }
    }
    if (!std::isfinite(lo) || !std::isfinite(hi)) return false;
    out[static_cast<std::size_t>(c)] = {lo, hi};
  }
  return true;
}

// bts_quantise over a run, in a form the compiler vectorises: convert first and clamp the
// integer after, which gives the same result as clamping first (bts_scaling keeps every x of
// the data it was made from within a few counts of the int16 range, far inside int32).
void quantise_run(const float* src, std::size_t n, double mean, BtsScaling s, std::int16_t* out) {
  const double slope = static_cast<double>(s.slope), offset = static_cast<double>(s.offset);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = slope * (mean + static_cast<double>(src[i])) + offset;
    std::int32_t k = static_cast<std::int32_t>(x + std::copysign(kBtsHalfBelow, x));
    k = std::min(std::max(k, -32768), 32767);
    out[i] = static_cast<std::int16_t>(k);
  }
}

std::string encode_header(const BtsHeader& h) {
  std::string out;
  out.reserve(kBtsHeaderBytes + h.description.size());
  put_le(out, h.id);
  for (const std::int32_t n : {h.nz, h.ny, h.n_tower, h.nt}) put_le(out, n);
  for (const float x : {h.dz_m, h.dy_m, h.dt_s, h.u_hub_ms, h.z_hub_m, h.z_bottom_m})
    put_le(out, x);
  for (const auto& s : h.scaling) {
    put_le(out, s.slope);
    put_le(out, s.offset);
  }
  put_le(out, static_cast<std::int32_t>(h.description.size()));
  out += h.description;
  return out;
}

// Time steps per block: about 1 MiB of int16 output, 16 .. 256 steps (each point's series is
// read 64 .. 1024 bytes at a time, whole cache lines).
std::size_t block_steps(std::size_t values_per_step, std::size_t nt) {
  const std::size_t by_size = (std::size_t{1} << 20) / (values_per_step * 2 + 1);
  return std::min(nt, std::clamp<std::size_t>(by_size, 16, 256));
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

}  // namespace

std::string sanitize_bts_description(std::string_view text, std::size_t max_bytes) {
  return printable(text, max_bytes);
}

BtsScaling bts_scaling(double min, double max) {
  const double range = max - min;
  double slope = range > 0.0 ? 65535.0 / range : 1.0;
  // A range too small for float32 to resolve at the values' magnitude (or a slope that would
  // overflow): the stored offset would be off by more than 64 counts, so treat it as constant.
  const double magnitude = std::max(std::abs(min), std::abs(max));
  if (!std::isfinite(static_cast<float>(slope)) || slope * magnitude > 1073741824.0) slope = 1.0;
  BtsScaling s;
  s.slope = static_cast<float>(slope);
  s.offset = static_cast<float>(-32768.0 - static_cast<double>(s.slope) * min);
  return s;
}

BoxFileResult<BtsWriteSummary> write_bts(const std::string& path, const Box& box,
                                         const BtsOptions& options) {
  WINDLOG_TRY(check_box(path, box));
  std::array<Range, 3> ranges{};
  if (!component_ranges(box, ranges))
    return boxfile_error(BoxFileErrc::kInvalidArgument,
                         path + ": cannot write a .bts: the box holds a NaN or infinite value");

  BtsWriteSummary summary;
  BtsHeader& h = summary.header;
  h.id = box.periodic_time ? kBtsIdPeriodic : kBtsIdNonPeriodic;
  h.nz = static_cast<std::int32_t>(box.n2);
  h.ny = static_cast<std::int32_t>(box.n1);
  h.n_tower = 0;
  h.nt = static_cast<std::int32_t>(box.nt);
  h.dz_m = static_cast<float>(box.d2_m);
  h.dy_m = static_cast<float>(box.d1_m);
  h.dt_s = static_cast<float>(box.dt_s);
  h.u_hub_ms = static_cast<float>(box.hub_speed_ms);
  h.z_hub_m = static_cast<float>(box.hub_height_m);
  h.z_bottom_m = static_cast<float>(box.z_bottom_m);
  for (std::size_t c = 0; c < 3; ++c) {
    h.scaling[c] = bts_scaling(ranges[c].min, ranges[c].max);
    summary.step_ms[c] = 1.0 / static_cast<double>(h.scaling[c].slope);
    summary.min_ms[c] = ranges[c].min;
    summary.max_ms[c] = ranges[c].max;
  }
  h.description = sanitize_bts_description(options.description);

  AtomicOutput out;
  auto file = out.create(path);
  WINDLOG_TRY(file);
  WINDLOG_TRY((*file)->write(encode_header(h)));

  // Time-major in the file, point-major in the box: transpose one block of steps at a time.
  const std::size_t ny = box.n1, nz = box.n2, nt = box.nt;
  const std::size_t step_values = ny * nz * 3;
  const std::size_t block = block_steps(step_values, nt);
  std::vector<std::int16_t> buf(block * step_values), run(block);
  for (std::size_t t0 = 0; t0 < nt; t0 += block) {
    const std::size_t nb = std::min(block, nt - t0);
    for (int c = 0; c < 3; ++c) {
      const BtsScaling s = h.scaling[static_cast<std::size_t>(c)];
      for (std::size_t iz = 0; iz < nz; ++iz) {
        const double mean = c == 0 ? box.mean_u_ms[iz] : 0.0;
        for (std::size_t iy = 0; iy < ny; ++iy) {
          quantise_run(box.series(c, iy, iz) + t0, nb, mean, s, run.data());
          std::int16_t* dst = buf.data() + (iz * ny + iy) * 3 + static_cast<std::size_t>(c);
          for (std::size_t b = 0; b < nb; ++b) dst[b * step_values] = run[b];
        }
      }
    }
    to_little_endian(buf.data(), nb * step_values);
    WINDLOG_TRY((*file)->write(buf.data(), nb * step_values * sizeof(std::int16_t)));
  }
  summary.bytes = (*file)->bytes();
  WINDLOG_TRY(out.commit());
  return summary;
}

BoxFileResult<BtsFile> read_bts(const std::string& path) {
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(path.c_str(), "rb"));
  if (!f) return io_error(path, "cannot open", errno);
  struct stat st {};
  if (::fstat(fileno(f.get()), &st) != 0) return io_error(path, "cannot stat", errno);
  const auto size = static_cast<std::uint64_t>(st.st_size);
  const auto format = [&](const std::string& what) {
    return boxfile_error(BoxFileErrc::kFormat, path + ": " + what);
  };
  if (size < kBtsHeaderBytes)
    return format("too short for a TurbSim .bts file: " + std::to_string(size) +
                  " bytes, the header alone is " + std::to_string(kBtsHeaderBytes));
  const auto read = [&](void* dst, std::size_t n) -> BoxFileResult<void> {
    if (std::fread(dst, 1, n, f.get()) == n) return {};
    if (std::ferror(f.get())) return io_error(path, "cannot read", errno);
    return format("ended early (the file shrank while being read)");
  };

  unsigned char raw[kBtsHeaderBytes];
  WINDLOG_TRY(read(raw, sizeof raw));
  BtsFile out;
  BtsHeader& h = out.header;
  h.id = get_le<std::int16_t>(raw);
  if (h.id != kBtsIdNonPeriodic && h.id != kBtsIdPeriodic)
    return format("not a TurbSim full-field .bts file: ID " + std::to_string(h.id) +
                  " (expected 7, or 8 for a periodic box)");
  h.nz = get_le<std::int32_t>(raw + 2);
  h.ny = get_le<std::int32_t>(raw + 6);
  h.n_tower = get_le<std::int32_t>(raw + 10);
  h.nt = get_le<std::int32_t>(raw + 14);
  float* floats[] = {&h.dz_m, &h.dy_m, &h.dt_s, &h.u_hub_ms, &h.z_hub_m, &h.z_bottom_m};
  for (std::size_t i = 0; i < 6; ++i) *floats[i] = get_le<float>(raw + 18 + 4 * i);
  for (std::size_t c = 0; c < 3; ++c) {
    h.scaling[c].slope = get_le<float>(raw + 42 + 8 * c);
    h.scaling[c].offset = get_le<float>(raw + 46 + 8 * c);
  }
  const auto len_desc = get_le<std::int32_t>(raw + 66);
  if (h.nz <= 0 || h.ny <= 0 || h.nt <= 0 || h.n_tower < 0 || len_desc < 0)
    return format("bad header counts: nz = " + std::to_string(h.nz) +
                  ", ny = " + std::to_string(h.ny) + ", nt = " + std::to_string(h.nt) +
                  " (each must be > 0), " + "n_tower = " + std::to_string(h.n_tower) +
                  ", LenDesc = " + std::to_string(len_desc) + " (each must be >= 0)");
  for (const auto& s : h.scaling)
    if (!std::isfinite(s.slope) || s.slope == 0.0f || !std::isfinite(s.offset))
      return format("bad scaling: slope " + std::to_string(s.slope) + ", offset " +
                    std::to_string(s.offset) + " (the slope must be finite and non-zero)");

  // Each step holds the grid's ny nz points, then the tower's n_tower points, 3 int16 each.
  const auto ny = static_cast<std::uint64_t>(h.ny), nz = static_cast<std::uint64_t>(h.nz);
  const std::uint64_t step_points = ny * nz + static_cast<std::uint64_t>(h.n_tower);
  std::uint64_t step_bytes = 0, data_bytes = 0, expected = 0;
  const bool overflow =
      __builtin_mul_overflow(step_points, std::uint64_t{6}, &step_bytes) ||
      __builtin_mul_overflow(step_bytes, static_cast<std::uint64_t>(h.nt), &data_bytes) ||
      __builtin_add_overflow(data_bytes, kBtsHeaderBytes + static_cast<std::uint64_t>(len_desc),
                             &expected);
  if (overflow || expected != size)
    return format("size mismatch: the header (nz = " + std::to_string(h.nz) +
                  ", ny = " + std::to_string(h.ny) + ", n_tower = " + std::to_string(h.n_tower) +
                  ", nt = " + std::to_string(h.nt) + ", LenDesc = " + std::to_string(len_desc) +
                  ") implies " +
                  (overflow ? std::string("more than 2^64") : std::to_string(expected)) +
                  " bytes, the file has " + std::to_string(size));

  std::string desc(static_cast<std::size_t>(len_desc), '\0');
  WINDLOG_TRY(read(desc.data(), desc.size()));
  h.description = printable(desc, desc.size());

  const std::size_t nt = static_cast<std::size_t>(h.nt);
  out.box = Box(wind::BoxPlane::kVertical, static_cast<std::size_t>(ny),
                static_cast<std::size_t>(nz), nt, 3);
  if (!out.box.ok())
    return boxfile_error(BoxFileErrc::kIo, path + ": cannot allocate the box (" +
                                               std::to_string(3 * ny * nz * nt * 4) + " bytes)");
  Box& box = out.box;
  box.d1_m = static_cast<double>(h.dy_m);
  box.d2_m = static_cast<double>(h.dz_m);
  box.dt_s = static_cast<double>(h.dt_s);
  box.hub_height_m = static_cast<double>(h.z_hub_m);
  box.hub_speed_ms = static_cast<double>(h.u_hub_ms);
  box.z_bottom_m = static_cast<double>(h.z_bottom_m);
  box.periodic_time = h.periodic();
  box.mean_u_ms.assign(box.n2, 0.0);
  out.bytes = size;

  const std::size_t step_values = static_cast<std::size_t>(step_points) * 3;
  const std::size_t block = block_steps(step_values, nt);
  std::vector<std::int16_t> buf(block * step_values), run(block);
  for (std::size_t t0 = 0; t0 < nt; t0 += block) {
    const std::size_t nb = std::min(block, nt - t0);
    WINDLOG_TRY(read(buf.data(), nb * step_values * sizeof(std::int16_t)));
    to_little_endian(buf.data(), nb * step_values);  // its own inverse
    for (int c = 0; c < 3; ++c) {
      const BtsScaling s = h.scaling[static_cast<std::size_t>(c)];
      const double slope = static_cast<double>(s.slope), offset = static_cast<double>(s.offset);
      for (std::size_t iz = 0; iz < box.n2; ++iz)
        for (std::size_t iy = 0; iy < box.n1; ++iy) {
          const std::int16_t* src =
              buf.data() + (iz * box.n1 + iy) * 3 + static_cast<std::size_t>(c);
          for (std::size_t b = 0; b < nb; ++b) run[b] = src[b * step_values];
          float* dst = box.series(c, iy, iz) + t0;
          for (std::size_t b = 0; b < nb; ++b)
            dst[b] = static_cast<float>((static_cast<double>(run[b]) - offset) / slope);
        }
    }
  }
  return out;
}

}  // namespace windlog::boxfile
