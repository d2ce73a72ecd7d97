#include "wind/taylor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace windlog::wind {
namespace {

constexpr float kExact = 1e-4f;  // float rounding of values ~1e3

// A hand-made field whose value encodes (point, sample): u = 1000 p + k + mean, v = -u.
Field ramp_field(std::size_t points, std::size_t samples, double dt_s, double spacing_m,
                 double mean_ms) {
  Field f;
  f.points = points;
  f.samples = samples;
  f.dt_s = dt_s;
  f.spacing_m = spacing_m;
  f.mean_speed_ms = mean_ms;
  f.u.resize(points * samples);
  f.v.resize(points * samples);
  for (std::size_t p = 0; p < points; ++p) {
    for (std::size_t k = 0; k < samples; ++k) {
      const float value = static_cast<float>(1000.0 * p + k);
      f.u[p * samples + k] = value + static_cast<float>(mean_ms);
      f.v[p * samples + k] = -value;
    }
  }
  return f;
}

TEST(Taylor, StreamwiseOffsetIsATimeShiftOfXOverU) {
  constexpr double kU = 2.0, kDt = 0.5;
  const Field f = ramp_field(3, 100, kDt, 1.0, kU);
  // dx = U dt: node i sees the line i samples earlier.
  TaylorGrid grid{5, 1, kU * kDt, 1.0};
  std::vector<float> u(5), v(5);
  ASSERT_TRUE(sample_field(f, grid, 40 * kDt, u, v));
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_NEAR(u[i], 40.0f - static_cast<float>(i) + static_cast<float>(kU), kExact) << i;
    EXPECT_NEAR(v[i], -(40.0f - static_cast<float>(i)), kExact) << i;
  }
  // A quarter-sample offset interpolates linearly (exact on a ramp).
  grid.dx_m = 0.25 * kU * kDt;
  ASSERT_TRUE(sample_field(f, grid, 40 * kDt, u, v));
  EXPECT_NEAR(v[1], -39.75f, kExact);
  EXPECT_NEAR(v[3], -39.25f, kExact);
}

TEST(Taylor, LateralPositionInterpolatesBetweenPointsAndClampsAtTheEdges) {
  const Field f = ramp_field(3, 100, 1.0, 2.0, 1.0);
  const TaylorGrid grid{1, 6, 1.0, 1.0};  // y = 0..5 m, points at 0, 2, 4 m
  std::vector<float> u(6), v(6);
  ASSERT_TRUE(sample_field(f, grid, 10.0, u, v));
  const float expected[] = {10, 510, 1010, 1510, 2010, 2010};  // y = 5 m clamps to point 2
  for (std::size_t j = 0; j < 6; ++j) EXPECT_NEAR(v[j], -expected[j], kExact) << j;
}

TEST(Taylor, FieldTimeWrapsWithTheBlockPeriod) {
  const Field f = ramp_field(1, 10, 1.0, 1.0, 1.0);
  const TaylorGrid grid{1, 1, 1.0, 1.0};
  std::vector<float> u(1), v(1), u2(1), v2(1);
  ASSERT_TRUE(sample_field(f, grid, 3.0, u, v));
  ASSERT_TRUE(sample_field(f, grid, 13.0, u2, v2));
  EXPECT_EQ(v[0], v2[0]);
  ASSERT_TRUE(sample_field(f, grid, -7.0, u2, v2));
  EXPECT_EQ(v[0], v2[0]);
}

TEST(TaylorHistory, SamplesTheStreamLaggedByXOverU) {
  constexpr std::size_t kPoints = 2;
  constexpr double kDt = 0.1, kU = 3.0;
  auto h = TaylorHistory::create(kPoints, 50, kDt, 1.0);
  ASSERT_TRUE(h);
  // Push 80 steps (the ring wraps) of u = 100 p + k, v = k.
  for (std::size_t k = 0; k < 80; ++k) {
    const float u[kPoints] = {static_cast<float>(k), static_cast<float>(100 + k)};
    const float v[kPoints] = {static_cast<float>(k), static_cast<float>(k)};
    ASSERT_TRUE(h->push(1, u, v));
  }
  EXPECT_EQ(h->size(), 50u);
  EXPECT_NEAR(h->history_s(), 4.9, 1e-12);
  const TaylorGrid grid{4, 2, kU * kDt * 2.5, 1.0};  // each node 2.5 steps further back
  std::vector<float> u(8), v(8);
  ASSERT_TRUE(h->sample(grid, kU, 0.0, u, v));
  for (std::size_t i = 0; i < 4; ++i) {
    const float expected = 79.0f - 2.5f * static_cast<float>(i);
    EXPECT_NEAR(u[i], expected, kExact) << i;
    EXPECT_NEAR(u[4 + i], 100.0f + expected, kExact) << i;
  }
  // behind_s adds to the lag; lags past the oldest held step clamp to it (step 30).
  ASSERT_TRUE(h->sample(grid, kU, 1.0, u, v));
  EXPECT_NEAR(u[0], 69.0f, kExact);
  ASSERT_TRUE(h->sample(grid, kU, 100.0, u, v));
  EXPECT_NEAR(u[0], 30.0f, kExact);
}

// A periodic lateral domain wraps y with period points x spacing: rows past the last point
// interpolate towards point 0 and repeat with the period; a line clamps them to its last point.
TEST(TaylorHistory, APeriodicDomainWrapsYAndALineClamps) {
  constexpr std::size_t kPoints = 4;
  constexpr double kSpacing = 0.5;
  const float u[kPoints] = {0.0f, 1.0f, 2.0f, 3.0f};
  const float v[kPoints] = {0.0f, 0.0f, 0.0f, 0.0f};
  const TaylorGrid grid{1, 12, 1.0, 0.25};  // y = 0 .. 2.75 m: 1.4 periods of 2 m
  std::vector<float> out_u(12), out_v(12);
  for (LateralDomain lateral : {LateralDomain::kPeriodic, LateralDomain::kLine}) {
    auto h = TaylorHistory::create(kPoints, 4, 0.1, kSpacing, lateral);
    ASSERT_TRUE(h);
    ASSERT_TRUE(h->push(1, u, v));
    ASSERT_TRUE(h->sample(grid, 1.0, 0.0, out_u, out_v));
    for (std::size_t j = 0; j < 12; ++j) {
      const double pos = static_cast<double>(j) * 0.25 / kSpacing;  // in points
      double expected = std::min(pos, 3.0);
      if (lateral == LateralDomain::kPeriodic) {
        const double wrapped = std::fmod(pos, 4.0);
        // Between point 3 and point 0 (the seam) the value goes from 3 back to 0.
        expected = wrapped <= 3.0 ? wrapped : 3.0 * (4.0 - wrapped);
      }
      EXPECT_NEAR(out_u[j], expected, kExact) << lateral_domain_name(lateral) << " row " << j;
    }
  }
}

TEST(TaylorHistory, RejectsBadUse) {
  EXPECT_FALSE(TaylorHistory::create(0, 10, 1.0, 1.0));
  EXPECT_FALSE(TaylorHistory::create(1, 1, 1.0, 1.0));
  auto h = TaylorHistory::create(2, 10, 1.0, 1.0);
  ASSERT_TRUE(h);
  std::vector<float> u(4), v(4);
  const TaylorGrid grid{2, 2, 1.0, 1.0};
  EXPECT_FALSE(h->sample(grid, 1.0, 0.0, u, v));  // nothing pushed yet
  const std::vector<float> one(3);
  EXPECT_EQ(h->push(1, one, one).error().code, SynthesisErrc::kSizeMismatch);
  const std::vector<float> ok(2, 1.0f);
  ASSERT_TRUE(h->push(1, ok, ok));
  EXPECT_FALSE(h->sample(grid, 0.0, 0.0, u, v));
  std::vector<float> wrong(3);
  EXPECT_EQ(h->sample(grid, 1.0, 0.0, wrong, v).error().code, SynthesisErrc::kSizeMismatch);
}

}  // namespace
}  // namespace windlog::wind
