#include "daemon/live_field.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "daemon/live_model.hpp"
#include "protocol/field_frame.hpp"
#include "wind/profile.hpp"

namespace windlog::daemon {
namespace {

constexpr double kRateHz = 20;
constexpr double kDt = 1.0 / kRateHz;
constexpr double kSensorM = 3.0;
constexpr double kAlpha = 0.22;
constexpr double kInitialMs = 3.81;
constexpr double kValueTol = 1e-4;  // float arrays, exact up to rounding

LiveFieldOptions options() {
  LiveFieldOptions o;
  o.points = 4;
  o.spacing_m = 1.0;
  o.rate_hz = kRateHz;
  o.lowcut_hz = 0.05;
  o.history_s = 20;
  o.seed = 11;
  o.sensor_height_m = kSensorM;
  o.alpha = kAlpha;
  o.initial_speed_ms = kInitialMs;
  o.ahead_s = 0.5;
  return o;
}

std::unique_ptr<LiveField> make_field(const LiveFieldOptions& opt = options()) {
  Config c;
  c.site.height_m = kSensorM;
  c.site.roughness_m = 0.3;
  c.model.default_speed_ms = kInitialMs;
  const LiveModel m = default_model(c);
  auto f = LiveField::create(opt, m.u, m.v);
  if (!f) throw std::runtime_error(f.error());
  return std::move(*f);
}

server::GroupKey key(int nx, int ny, double dx_m, double height_m) {
  server::GroupKey k;
  k.grid = {nx, ny, dx_m, 1.0};
  k.rate_hz = kRateHz;
  k.height_m = height_m;
  k.components = protocol::kComponentU | protocol::kComponentV;
  return k;
}

protocol::FieldFrame decode(const server::SharedFrame& f) {
  auto v = protocol::decode_field_frame(*f);
  if (!v) throw std::runtime_error(v.error().message);
  return std::move(*v);
}

TEST(LiveField, BeforeAnySampleTheLowBandIsTheDefaultSpeed) {
  auto field = make_field();
  const auto f = decode(field->render(key(2, 2, 1, kSensorM), 0, 100 * kDt));
  EXPECT_NEAR(f.header.mean_speed_ms, kInitialMs, 1e-5);
  EXPECT_TRUE(f.header.flags & protocol::kFlagDefaultModel);
  EXPECT_EQ(f.header.seq, 0u);
}

TEST(LiveField, HeightScalesTheWholeVelocityByThePowerLaw) {
  auto field = make_field();
  const double t = 200 * kDt;
  const auto at_sensor = decode(field->render(key(1, 4, 1, kSensorM), 0, t));
  const auto at_grass = decode(field->render(key(1, 4, 1, 0.5), 0, t));
  const double factor = wind::scale_to_height(1.0, kSensorM, 0.5, kAlpha);
  EXPECT_NEAR(at_grass.header.mean_speed_ms, kInitialMs * factor, 1e-5);
  for (std::size_t i = 0; i < at_sensor.u.size(); ++i) {
    EXPECT_NEAR(at_grass.u[i], static_cast<double>(at_sensor.u[i]) * factor, kValueTol);
    EXPECT_NEAR(at_grass.v[i], static_cast<double>(at_sensor.v[i]) * factor, kValueTol);
  }
}

TEST(LiveField, TaylorDownstreamPointsSeeTheUpstreamPast) {
  auto field = make_field();
  constexpr int kLagSteps = 5;
  const double dx_m = kInitialMs * kLagSteps * kDt;  // x / U = 5 steps
  const double t0 = 300 * kDt;
  const auto upstream = decode(field->render(key(1, 4, dx_m, kSensorM), 0, t0));
  const auto later = decode(field->render(key(2, 4, dx_m, kSensorM), 1, t0 + kLagSteps * kDt));
  for (int row = 0; row < 4; ++row) {
    EXPECT_NEAR(later.u[static_cast<std::size_t>(row) * 2 + 1],
                upstream.u[static_cast<std::size_t>(row)], kValueTol)
        << "row " << row;
  }
  // And the field does move: the point at x = 0 changed over those 5 steps.
  EXPECT_NE(later.u[0], upstream.u[0]);
}

TEST(LiveField, LowBandFollowsTheMeasuredSpeed) {
  auto field = make_field();
  constexpr double kMeasuredMs = 8.0;
  // Many samples in quick succession: the 0.05 Hz low-pass of a constant settles on it.
  for (int i = 0; i < 400; ++i) field->on_sample(kMeasuredMs);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_NEAR(field->low_band_ms(), kMeasuredMs, 0.01);
  const auto f = decode(field->render(key(1, 1, 1, kSensorM), 0, field->field_time_s()));
  EXPECT_NEAR(f.header.mean_speed_ms, kMeasuredMs, 0.01);
  EXPECT_GT(field->lowband_delay_s(), 1.0);
}

// The log says when coherence cannot show: points too far apart to be coherent even at the
// cut-off, a grid finer than the points (interpolated rows) or wider than their line (repeated
// rows), each grid shape once. Periodic domains wrap instead, so a wider grid is fine there.
TEST(LiveField, ASpacingOrGridTooCoarseForTheCoherenceIsLogged) {
  LiveFieldOptions coarse = options();
  coarse.spacing_m = 200.0;
  ::testing::internal::CaptureStderr();
  auto far = make_field(coarse);
  EXPECT_NE(::testing::internal::GetCapturedStderr().find("too coarse"), std::string::npos);

  auto field = make_field();  // 4 points 1 m apart: a 3 m line
  ::testing::internal::CaptureStderr();
  server::GroupKey fine = key(1, 4, 1, kSensorM);
  fine.grid.dy_m = 0.25;
  field->render(fine, 0, 100 * kDt);
  server::GroupKey wide = key(1, 8, 1, kSensorM);  // 7 m
  field->render(wide, 0, 100 * kDt);
  field->render(wide, 1, 101 * kDt);
  const std::string log = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(log.find("finer than field.spacing_m"), std::string::npos) << log;
  const auto first = log.find("7 m wide");
  ASSERT_NE(first, std::string::npos) << log;
  EXPECT_EQ(log.find("7 m wide", first + 1), std::string::npos) << "warned twice: " << log;

  LiveFieldOptions periodic = options();
  periodic.lateral = wind::LateralDomain::kPeriodic;
  auto tiled = make_field(periodic);
  ::testing::internal::CaptureStderr();
  const auto f = decode(tiled->render(wide, 0, 100 * kDt));
  EXPECT_EQ(::testing::internal::GetCapturedStderr().find("wide"), std::string::npos);
  // Row 4 (y = 4 m) is point 0 again: the field tiles with period points x spacing.
  EXPECT_EQ(f.u[4], f.u[0]);
  EXPECT_EQ(f.v[4], f.v[0]);
  EXPECT_NE(f.u[1], f.u[0]);
}

// Two fields of the same seed, one streamed as f32 and one as f16, over several frames: the f16
// values are the f32 values rounded to the nearest binary16 (relative error at most 2^-11, the
// half of binary16's 10-bit mantissa ulp). A truncating conversion, or f16 frames taken as f32,
// would fail it.
TEST(LiveField, F16FramesAreTheF32FramesRoundedToHalf) {
  auto f32_field = make_field();
  auto f16_field = make_field();
  server::GroupKey k32 = key(8, 4, 0.5, 0.5);
  server::GroupKey k16 = k32;
  k16.encoding = protocol::FrameEncoding::kF16;
  double worst_rel = 0;
  int above_half_ulp_of_truncation = 0;
  std::size_t normal_values = 0;
  for (std::uint64_t seq = 0; seq < 20; ++seq) {
    const double t = 100 * kDt + static_cast<double>(seq) * kDt;
    const auto full_bytes = f32_field->render(k32, seq, t);
    const auto half_bytes = f16_field->render(k16, seq, t);
    ASSERT_EQ(half_bytes->size(), 64 + (full_bytes->size() - 64) / 2);
    const auto full = decode(full_bytes);
    const auto half = decode(half_bytes);
    ASSERT_EQ(half.header.encoding, protocol::FrameEncoding::kF16);
    ASSERT_EQ(full.header.encoding, protocol::FrameEncoding::kF32);
    EXPECT_EQ(half.header.mean_speed_ms, full.header.mean_speed_ms);
    for (const auto& [a, b] : {std::pair{&full.u, &half.u}, std::pair{&full.v, &half.v}}) {
      ASSERT_EQ(a->size(), b->size());
      for (std::size_t i = 0; i < a->size(); ++i) {
        const auto x = static_cast<double>((*a)[i]);
        if (std::fabs(x) < 0x1p-14) continue;  // subnormal halves: absolute error 2^-25
        ++normal_values;
        const auto y = static_cast<double>((*b)[i]);
        const double rel = std::fabs(y - x) / std::fabs(x);
        worst_rel = std::max(worst_rel, rel);
        // Truncation's error exceeds half an ulp for about half the values.
        const double ulp = std::ldexp(1.0, std::ilogb(x) - 10);
        if (std::fabs(y - x) > 0.5 * ulp) ++above_half_ulp_of_truncation;
      }
    }
  }
  ASSERT_GT(normal_values, 1000u);
  EXPECT_LE(worst_rel, 0x1p-11);
  EXPECT_GT(worst_rel, 0x1p-14) << "f16 values look exact: were they rounded at all?";
  EXPECT_EQ(above_half_ulp_of_truncation, 0);
}

}  // namespace
}  // namespace windlog::daemon
