#pragma once
// Internal to windlog_boxfile (bts.cpp, texture.cpp): the scan both writers make over every
// series of a box before they choose its quantisation scale.

#include <cstddef>

namespace windlog::boxfile::detail {

struct Extremes {
  float lo, hi;  // the smallest and the largest value
  bool finite;   // every value is finite: no NaN, no infinity
};

// The extremes of s[0 .. n) and whether every value is finite; n >= 1 (s[0] seeds the scan).
// lo and hi are meaningful only when finite is true: a NaN compares false both ways, so whether
// it shows in lo or hi depends on where it stands. Callers check finite first.
//
// Vectorisable by design: the values go through eight independent lanes, each with its own
// running min, max and non-finite flag, merged only at the end. A single running min is a
// loop-carried dependency chain that the compiler must keep in order (reordering float
// comparisons could change the result where a NaN stands), so it would scan one value at a time;
// eight lanes give it eight chains to run side by side in SIMD registers. The finite test looks
// at the exponent bits (all ones: NaN or infinite), an integer mask that vectorises in the same
// loop, with no branch.
Extremes series_extremes(const float* s, std::size_t n);

}  // namespace windlog::boxfile::detail
