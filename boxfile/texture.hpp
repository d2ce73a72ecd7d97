#pragma once
// An engine texture of a horizontal box: one 16-bit two-channel PNG per time step, and a JSON
// sidecar with the scales, spacings and periods, in a new directory:
//
//   PATH/frame_00000.png ... frame_<nt-1>.png   (at least 5 digits: "frame_%05d.png")
//   PATH/texture.json
//
// Each frame is PNG colour type gray + alpha, bit depth 16 (samples big-endian, as PNG
// stores them): channel 0 (gray) = u, the full along-wind speed (fluctuation + mean_u_ms[0]);
// channel 1 (alpha) = v. A map view from above: image column i = x index i (x increases to the
// right, downwind), image row r = y index n1 - 1 - r (y increases upward). One linear scale per
// channel over the whole sequence: value_ms = offset_ms + scale_ms * texel / 65535. The box is
// periodic in x, y and time, so the texture tiles and the frames loop (docs/box-formats.md).
//
// The directory is built under a temporary sibling name and renamed into place at the end
// (AtomicDirectory): PATH is there complete, or not at all.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "boxfile/atomic_output.hpp"
#include "wind/box.hpp"

namespace windlog::boxfile {

inline constexpr int kTextureFormatVersion = 1;
inline constexpr const char* kTextureFramePattern = "frame_%05d.png";

struct TextureOptions {
  // zlib level, 0 .. 9. Turbulence is noise that compresses little; level 9 costs several
  // times level 1 for a few percent.
  int compression_level = 3;
};

struct TextureChannel {
  std::string name;  // "u" or "v"
  double offset_ms = 0.0, scale_ms = 1.0;
};

struct TextureSummary {
  std::string path;
  std::size_t frames = 0, width = 0, height = 0;
  std::array<TextureChannel, 2> channels{};
  std::uint64_t bytes = 0;  // every frame and the sidecar
};

// "frame_00042.png" for 42.
std::string texture_frame_name(std::size_t index);

// Writes the frames and texture.json of `box` into the new directory `path`. The box must be
// ok(), kHorizontal (axis 1 = y, n1 rows; axis 2 = x, n2 columns), with components >= 2 (u and
// v; a w is ignored), n1 and n2 in 1 .. 1,000,000 (libpng's limit), nt >= 1, mean_u_ms not
// empty, finite d1_m, d2_m, dt_s > 0 and finite values: otherwise kInvalidArgument. kExists if
// `path` exists; kIo (with the path and strerror, or libpng's message) if anything cannot be
// written, and then no directory, temporary or frame is left behind.
BoxFileResult<TextureSummary> write_texture(const std::string& path, const wind::Box& box,
                                            const TextureOptions& options = {});

// One decoded PNG as stored: samples row by row from the top, channels interleaved, 16-bit
// samples as their value (8-bit ones as 0 .. 255). For the tests and tools.
struct TextureFrame {
  std::uint32_t width = 0, height = 0;
  int channels = 0;    // 1 gray, 2 gray + alpha, 3 RGB, 4 RGBA
  int bit_depth = 0;   // 8 or 16
  int color_type = 0;  // PNG_COLOR_TYPE_*
  std::vector<std::uint16_t> samples;
  std::uint16_t at(std::uint32_t row, std::uint32_t column, int channel) const {
    return samples[(static_cast<std::size_t>(row) * width + column) *
                       static_cast<std::size_t>(channels) +
                   static_cast<std::size_t>(channel)];
  }
};

// Reads a PNG with libpng. kIo if it cannot be opened, kFormat with libpng's message if it is
// not a PNG libpng can read (palette and sub-byte images are refused).
BoxFileResult<TextureFrame> read_texture_frame(const std::string& path);

}  // namespace windlog::boxfile
