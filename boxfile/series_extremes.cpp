#include "boxfile/series_extremes.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>

namespace windlog::boxfile::detail {

Extremes series_extremes(const float* s, std::size_t n) {
  constexpr std::size_t kLanes = 8;
  float lo[kLanes], hi[kLanes];
  std::uint32_t bad[kLanes];
  for (std::size_t j = 0; j < kLanes; ++j) lo[j] = hi[j] = s[0], bad[j] = 0;
  // A float is NaN or infinite exactly when its exponent bits are all ones.
  const auto non_finite = [](float v) {
    return (~std::bit_cast<std::uint32_t>(v) & 0x7f800000u) == 0 ? 1u : 0u;
  };
  std::size_t t = 0;
  for (; t + kLanes <= n; t += kLanes)
    for (std::size_t j = 0; j < kLanes; ++j) {
      const float v = s[t + j];
      lo[j] = v < lo[j] ? v : lo[j];
      hi[j] = v > hi[j] ? v : hi[j];
      bad[j] |= non_finite(v);
    }
  for (; t < n; ++t) {
    lo[0] = s[t] < lo[0] ? s[t] : lo[0];
    hi[0] = s[t] > hi[0] ? s[t] : hi[0];
    bad[0] |= non_finite(s[t]);
  }
  Extremes e{lo[0], hi[0], true};
  for (std::size_t j = 0; j < kLanes; ++j) {
    e.lo = std::min(e.lo, lo[j]);
    e.hi = std::max(e.hi, hi[j]);
    e.finite = e.finite && bad[j] == 0;
  }
  return e;
}

}  // namespace windlog::boxfile::detail
