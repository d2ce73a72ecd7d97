#include "boxfile/texture.hpp"

#include <png.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>

#include <nlohmann/json.hpp>

#include "boxfile/series_extremes.hpp"

namespace windlog::boxfile {
namespace {

using detail::Extremes;
using detail::series_extremes;
using wind::Box;

constexpr std::size_t kMaxSide = 1'000'000;  // libpng's default user limit on width and height

// libpng reports errors through a callback that must not return: it keeps the message and
// longjmps back to the setjmp of the function that called libpng. Those functions hold only
// trivially destructible locals (the C++ objects live in their callers), so the jump skips no
// destructor.
struct PngSink {
  char message[200] = "";
};

void on_png_error(png_structp png, png_const_charp text) {
  auto* sink = static_cast<PngSink*>(png_get_error_ptr(png));
  std::snprintf(sink->message, sizeof sink->message, "%s", text ? text : "unknown error");
  png_longjmp(png, 1);
}

void on_png_warning(png_structp, png_const_charp) {}

// One 16-bit gray + alpha image to `file`. A short fwrite is a libpng error ("Write Error").
bool encode_png(std::FILE* file, png_uint_32 width, png_uint_32 height, png_bytepp rows, int level,
                PngSink& sink) {
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, &sink, on_png_error, on_png_warning);
  if (!png) return std::snprintf(sink.message, sizeof sink.message, "out of memory"), false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    return std::snprintf(sink.message, sizeof sink.message, "out of memory"), false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_init_io(png, file);
  png_set_compression_level(png, level);
  png_set_IHDR(png, info, width, height, 16, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, rows);  // rows hold big-endian samples already: no png_set_swap
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

BoxFileResult<void> check_box(const std::string& path, const Box& box) {
  const auto bad = [&](const std::string& what) {
    return boxfile_error(BoxFileErrc::kInvalidArgument, path + ": cannot write a texture: " + what);
  };
  if (!box.ok()) return bad("the box holds no data");
  if (box.plane != wind::BoxPlane::kHorizontal)
    return bad("the box is a vertical plane; a texture is a horizontal x-y plane");
  if (box.components < 2)
    return bad("the box has " + std::to_string(box.components) + " component, a texture needs 2");
  if (box.n1 < 1 || box.n2 < 1 || box.n1 > kMaxSide || box.n2 > kMaxSide || box.nt < 1)
    return bad(std::to_string(box.n2) + " x " + std::to_string(box.n1) + " points, " +
               std::to_string(box.nt) + " steps (sides 1 .. 1000000, steps >= 1)");
  if (box.mean_u_ms.empty() || !std::isfinite(box.mean_u_ms[0])) return bad("no finite mean_u_ms");
  for (const double d : {box.d1_m, box.d2_m, box.dt_s})
    if (!(std::isfinite(d) && d > 0.0))
      return bad("dy, dx and dt must be finite and > 0 (" + std::to_string(box.d1_m) + " m, " +
                 std::to_string(box.d2_m) + " m, " + std::to_string(box.dt_s) + " s)");
  return {};
}

// offset = min and scale = max - min of channel c (u with the mean) over every point and step;
// false if a value is not finite.
bool channel_scale(const Box& box, int c, double mean, TextureChannel& out) {
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  for (std::size_t i2 = 0; i2 < box.n2; ++i2)
    for (std::size_t i1 = 0; i1 < box.n1; ++i1) {
      const Extremes e = series_extremes(box.series(c, i1, i2), box.nt);
      if (!e.finite) return false;
      lo = std::min(lo, e.lo);
      hi = std::max(hi, e.hi);
    }
  out.offset_ms = mean + static_cast<double>(lo);
  const double range = static_cast<double>(hi) - static_cast<double>(lo);
  out.scale_ms = range > 0.0 ? range : 1.0;
  return true;
}

nlohmann::json sidecar(const Box& box, const TextureSummary& s) {
  using nlohmann::json;
  json channels = json::array();
  for (std::size_t c = 0; c < 2; ++c)
    channels.push_back({{"name", s.channels[c].name},
                        {"channel", c},
                        {"png_channel", c == 0 ? "gray" : "alpha"},
                        {"offset_ms", s.channels[c].offset_ms},
                        {"scale_ms", s.channels[c].scale_ms},
                        {"includes_mean", c == 0}});
  const double nt = static_cast<double>(box.nt);
  return json{
      {"format", "windlog-wind-texture"},
      {"version", kTextureFormatVersion},
      {"frames",
       {{"count", box.nt},
        {"pattern", kTextureFramePattern},
        {"width", box.n2},
        {"height", box.n1},
        {"bit_depth", 16},
        {"color_type", "gray+alpha"}}},
      {"channels", channels},
      {"formula",
       "value_ms = offset_ms + scale_ms * texel / 65535, texel 0 .. 65535 (a 16-bit UNORM "
       "sample s in 0 .. 1: offset_ms + scale_ms * s)"},
      {"dx_m", box.d2_m},
      {"dy_m", box.d1_m},
      {"dt_s", box.dt_s},
      {"period_s", nt * box.dt_s},
      {"period_x_m", static_cast<double>(box.n2) * box.d2_m},
      {"period_y_m", static_cast<double>(box.n1) * box.d1_m},
      {"height_m", box.hub_height_m},
      {"mean_wind", {{"speed_ms", box.hub_speed_ms}, {"direction", "+x"}}},
      {"orientation",
       "map view from above: image column i is x = i dx_m (x to the right, downwind), image row "
       "r is y = (height - 1 - r) dy_m (y upward, to the left looking downwind); frame k is "
       "t = k dt_s; periodic in x, y and t (the texture tiles, the frames loop)"},
  };
}

}  // namespace

std::string texture_frame_name(std::size_t index) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "frame_%05zu.png", index);
  return buf;
}

BoxFileResult<TextureSummary> write_texture(const std::string& path, const Box& box,
                                            const TextureOptions& options) {
  WINDLOG_TRY(check_box(path, box));
  if (options.compression_level < 0 || options.compression_level > 9)
    return boxfile_error(BoxFileErrc::kInvalidArgument,
                         path + ": compression level " + std::to_string(options.compression_level) +
                             " (must be 0 .. 9)");
  TextureSummary s;
  s.path = path;
  s.frames = box.nt;
  s.width = box.n2;
  s.height = box.n1;
  const double means[2] = {box.mean_u_ms[0], 0.0};
  for (int c = 0; c < 2; ++c) {
    auto& ch = s.channels[static_cast<std::size_t>(c)];
    ch.name = c == 0 ? "u" : "v";
    if (!channel_scale(box, c, means[c], ch))
      return boxfile_error(
          BoxFileErrc::kInvalidArgument,
          path + ": cannot write a texture: " + ch.name + " holds a NaN or infinite value");
  }

  auto dir = AtomicDirectory::create(path);
  WINDLOG_TRY(dir);

  // Frames are time-major and the box point-major: gather a block of frames at a time (about
  // 8 MiB of texels), each point's series read in one run.
  const std::size_t w = box.n2, h = box.n1, frame_bytes = w * h * 4;
  const std::size_t block = std::clamp<std::size_t>((std::size_t{8} << 20) / frame_bytes, 1, 64);
  std::vector<png_byte> texels(std::min(block, box.nt) * frame_bytes);
  std::vector<png_bytep> rows(h);
  for (std::size_t t0 = 0; t0 < box.nt; t0 += block) {
    const std::size_t nb = std::min(block, box.nt - t0);
    for (int c = 0; c < 2; ++c) {
      const TextureChannel& ch = s.channels[static_cast<std::size_t>(c)];
      const double to_texel = 65535.0 / ch.scale_ms, base = means[c] - ch.offset_ms;
      for (std::size_t iy = 0; iy < h; ++iy)
        for (std::size_t ix = 0; ix < w; ++ix) {
          const float* src = box.series(c, iy, ix) + t0;
          png_bytep dst = texels.data() + ((h - 1 - iy) * w + ix) * 4 + 2 * c;
          for (std::size_t b = 0; b < nb; ++b) {
            double x = (base + static_cast<double>(src[b])) * to_texel + 0.5;
            x = x < 0.0 ? 0.0 : (x > 65535.0 ? 65535.0 : x);
            const auto texel = static_cast<unsigned>(x);
            dst[b * frame_bytes] = static_cast<png_byte>(texel >> 8);  // PNG is big-endian
            dst[b * frame_bytes + 1] = static_cast<png_byte>(texel & 0xffu);
          }
        }
    }
    for (std::size_t b = 0; b < nb; ++b) {
      const std::string name = texture_frame_name(t0 + b);
      const std::string final_name = path + "/" + name;
      for (std::size_t r = 0; r < h; ++r) rows[r] = texels.data() + b * frame_bytes + r * w * 4;
      std::unique_ptr<std::FILE, FileCloser> f(std::fopen(dir->file(name).c_str(), "wb"));
      if (!f) return io_error(final_name, "cannot create (in " + dir->temp_path() + ")", errno);
      PngSink sink;
      errno = 0;
      const bool encoded =
          encode_png(f.get(), static_cast<png_uint_32>(w), static_cast<png_uint_32>(h), rows.data(),
                     options.compression_level, sink);
      const int write_errno = errno;
      if (!encoded) {
        if (std::ferror(f.get()) && write_errno != 0)
          return io_error(final_name, "cannot write", write_errno);
        return boxfile_error(BoxFileErrc::kIo, final_name + ": libpng: " + sink.message);
      }
      if (std::fflush(f.get()) != 0 || std::ferror(f.get()))
        return io_error(final_name, "cannot write", errno);
      const long size = std::ftell(f.get());
      if (std::fclose(f.release()) != 0) return io_error(final_name, "cannot close", errno);
      s.bytes += size > 0 ? static_cast<std::uint64_t>(size) : 0;
    }
  }

  const std::string json =
      sidecar(box, s).dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  WINDLOG_TRY(write_file_atomically(dir->file("texture.json"), json));
  s.bytes += json.size();
  WINDLOG_TRY(dir->commit());
  return s;
}

namespace {

// A libpng read in two steps (the header, then the rows into a buffer sized from it), each
// with its own setjmp; the C++ buffer is allocated between them, outside any jump.
struct PngReader {
  png_structp png = nullptr;
  png_infop info = nullptr;
  PngSink sink;
  PngReader(const PngReader&) = delete;
  PngReader& operator=(const PngReader&) = delete;
  PngReader() {
    png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &sink, on_png_error, on_png_warning);
    if (png) info = png_create_info_struct(png);
  }
  ~PngReader() {
    if (png) png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
  }
};

bool read_png_header(PngReader& r, std::FILE* file) {
  if (setjmp(png_jmpbuf(r.png))) return false;
  png_init_io(r.png, file);
  png_read_info(r.png, r.info);
  png_read_update_info(r.png, r.info);
  return true;
}

bool read_png_rows(PngReader& r, png_bytepp rows) {
  if (setjmp(png_jmpbuf(r.png))) return false;
  png_read_image(r.png, rows);
  png_read_end(r.png, nullptr);
  return true;
}

}  // namespace

BoxFileResult<TextureFrame> read_texture_frame(const std::string& path) {
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(path.c_str(), "rb"));
  if (!f) return io_error(path, "cannot open", errno);
  PngReader r;
  if (!r.png || !r.info) return boxfile_error(BoxFileErrc::kIo, path + ": libpng: out of memory");
  if (!read_png_header(r, f.get()))
    return boxfile_error(BoxFileErrc::kFormat, path + ": not a readable PNG: " + r.sink.message);
  TextureFrame frame;
  frame.width = png_get_image_width(r.png, r.info);
  frame.height = png_get_image_height(r.png, r.info);
  frame.bit_depth = png_get_bit_depth(r.png, r.info);
  frame.color_type = png_get_color_type(r.png, r.info);
  frame.channels = png_get_channels(r.png, r.info);
  if (frame.color_type == PNG_COLOR_TYPE_PALETTE || (frame.bit_depth != 8 && frame.bit_depth != 16))
    return boxfile_error(BoxFileErrc::kFormat,
                         path + ": a palette or " + std::to_string(frame.bit_depth) +
                             "-bit PNG (only 8- and 16-bit gray or colour are read)");
  const std::size_t row_bytes = png_get_rowbytes(r.png, r.info);
  std::vector<png_byte> raw(row_bytes * frame.height);
  std::vector<png_bytep> rows(frame.height);
  for (std::size_t y = 0; y < frame.height; ++y) rows[y] = raw.data() + y * row_bytes;
  if (!read_png_rows(r, rows.data()))
    return boxfile_error(BoxFileErrc::kFormat, path + ": damaged PNG: " + r.sink.message);
  const std::size_t n = static_cast<std::size_t>(frame.width) * frame.height *
                        static_cast<std::size_t>(frame.channels);
  frame.samples.resize(n);
  for (std::size_t y = 0; y < frame.height; ++y) {
    const png_byte* p = rows[y];
    std::uint16_t* out = frame.samples.data() + y * (n / frame.height);
    for (std::size_t i = 0; i < n / frame.height; ++i)
      out[i] =
          frame.bit_depth == 16 ? static_cast<std::uint16_t>((p[2 * i] << 8) | p[2 * i + 1]) : p[i];
  }
  return frame;
}

}  // namespace windlog::boxfile
