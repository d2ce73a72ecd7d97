// The stream generator's configuration rules: the block length that resolves a cut-off, and
// what create() accepts.
#include <algorithm>
#include <bit>
#include <cmath>
#include <string>

#include "wind/stream.hpp"

namespace windlog::wind {
namespace {

constexpr std::size_t kMinBlockSamples = 64;
constexpr std::size_t kMinRecommendedBlock = 1024;
constexpr std::size_t kDefaultBlock = 8192;
constexpr double kFilterSpanPerCutoff = 8.0;  // filter span >= 8 periods of the cut-off

}  // namespace

std::size_t StreamGenerator::recommended_block_samples(double dt_s, double lowcut_hz) {
  if (!(lowcut_hz > 0) || !(dt_s > 0)) return kDefaultBlock;
  const double taps = kFilterSpanPerCutoff / (lowcut_hz * dt_s);
  const double wanted = std::max(static_cast<double>(kMinRecommendedBlock), 2.0 * taps);
  constexpr double kMaxBlock = 1 << 24;  // 16 M samples: beyond that the cut-off is unrealistic
  return std::bit_ceil(static_cast<std::size_t>(std::min(wanted, kMaxBlock)));
}

Expected<void, SynthesisError> StreamGenerator::check(const Config& config) {
  if (config.points == 0) {
    return unexpected(
        SynthesisError{SynthesisErrc::kInvalidLength, "StreamGenerator: points must be >= 1"});
  }
  if (config.block_samples < kMinBlockSamples || !std::has_single_bit(config.block_samples)) {
    return unexpected(SynthesisError{SynthesisErrc::kInvalidLength,
                                     "StreamGenerator: block_samples must be a power of two >= 64, "
                                     "got " +
                                         std::to_string(config.block_samples)});
  }
  if (config.hop_samples > config.block_samples / 2) {
    return unexpected(
        SynthesisError{SynthesisErrc::kInvalidLength,
                       "StreamGenerator: hop_samples must be at most block_samples / 2 = " +
                           std::to_string(config.block_samples / 2) + ", got " +
                           std::to_string(config.hop_samples)});
  }
  if (!(config.dt_s > 0) || !std::isfinite(config.dt_s)) {
    return unexpected(
        SynthesisError{SynthesisErrc::kInvalidTimeStep,
                       "StreamGenerator: dt_s must be > 0, got " + std::to_string(config.dt_s)});
  }
  if (!(config.lowcut_hz >= 0) || !(config.lowcut_hz < 0.5 / config.dt_s)) {
    return unexpected(SynthesisError{SynthesisErrc::kInvalidCutoff,
                                     "StreamGenerator: lowcut_hz must lie in [0, Nyquist), got " +
                                         std::to_string(config.lowcut_hz)});
  }
  if (auto ok = check_coherence(config.coherence); !ok) {
    return unexpected(SynthesisError{ok.error().code, "StreamGenerator: " + ok.error().message});
  }
  if (!(config.spacing_m > 0) || !std::isfinite(config.spacing_m)) {
    return unexpected(SynthesisError{
        SynthesisErrc::kInvalidLength,
        "StreamGenerator: spacing_m must be > 0, got " + std::to_string(config.spacing_m)});
  }
  return {};
}

}  // namespace windlog::wind
