#include "wind/field.hpp"

#include <fftw3.h>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <vector>

#include "wind/lowband.hpp"
#include "wind/paper_cases.hpp"
#include "wind/spectral_test_support.hpp"
#include "wind/synthesis.hpp"

namespace windlog::wind {
namespace {

constexpr std::size_t kPoints = 8;
constexpr std::size_t kSamples = 4096;
constexpr double kDt = 0.25;             // 4 Hz field from a 1 Hz measurement
constexpr double kCutoffHz = 0.02;       // Step 3 cut-off
constexpr double kMaxCorrelation = 0.1;  // issue #2: high band uncorrelated, |rho| < 0.1
// The low band of every point is the same double series rounded to float once.
constexpr double kFloatTolerance = 1e-5;

SpectrumModel case1(ModelKind kind) {
  return paper_case_model(*paper_case_by_name("case1"), kind);
}

// A "measured" 1 Hz series lasting as long as the field: a synthesized case-1 record.
std::vector<double> measured_record() {
  SynthesisOptions opt;
  opt.samples = static_cast<std::size_t>(kSamples * kDt);
  opt.seed = 4242;
  opt.target_sigma_ms = 1.1;
  opt.mean_ms = 3.81;
  return *synthesize_series(case1(ModelKind::kOlesen), opt);
}

// Splits x into the bins strictly below `edge_hz` and the rest (zero-phase, via FFT).
void split(std::span<const double> x, double dt, double edge_hz, std::vector<double>& low,
           std::vector<double>& high) {
  const std::size_t n = x.size(), bins = n / 2 + 1;
  std::vector<double> in(x.begin(), x.end()), out(n);
  std::vector<std::complex<double>> spec(bins), keep(bins);
  fftw_plan f = fftw_plan_dft_r2c_1d(static_cast<int>(n), in.data(),
                                     reinterpret_cast<fftw_complex*>(spec.data()), FFTW_ESTIMATE);
  fftw_execute(f);
  fftw_destroy_plan(f);
  low.assign(n, 0);
  high.assign(n, 0);
  for (int part = 0; part < 2; ++part) {
    for (std::size_t k = 0; k < bins; ++k) {
      const bool below = k > 0 && static_cast<double>(k) / (n * dt) < edge_hz;
      keep[k] = (below == (part == 0) && k > 0) ? spec[k] / static_cast<double>(n) : 0.0;
    }
    fftw_plan b =
        fftw_plan_dft_c2r_1d(static_cast<int>(n), reinterpret_cast<fftw_complex*>(keep.data()),
                             out.data(), FFTW_ESTIMATE);
    fftw_execute(b);
    fftw_destroy_plan(b);
    (part == 0 ? low : high) = out;
  }
}

std::vector<double> point_series(const std::vector<float>& c, std::size_t p) {
  return std::vector<double>(c.begin() + static_cast<std::ptrdiff_t>(p * kSamples),
                             c.begin() + static_cast<std::ptrdiff_t>((p + 1) * kSamples));
}

using windlog::wind::testing::correlation;

struct Step3Field {
  Field field;
  std::vector<double> low_band;
};

Step3Field make_step3_field(std::uint64_t seed) {
  const std::vector<double> measured = measured_record();
  Step3Field s;
  s.low_band = *measured_low_band(measured, 1.0, kCutoffHz, kSamples, kDt);
  FieldOptions opt;
  opt.points = kPoints;
  opt.samples = kSamples;
  opt.dt_s = kDt;
  opt.seed = seed;
  opt.lowcut_hz = kCutoffHz;
  opt.target_sigma_u_ms = 1.1;
  s.field =
      *synthesize_field(case1(ModelKind::kOlesen), case1(ModelKind::kKaimalV), opt, s.low_band);
  return s;
}

TEST(Field, LowBandIsTheMeasuredOneAndIdenticalAtEveryPoint) {
  const Step3Field s = make_step3_field(7);
  const double edge = kCutoffHz * std::pow(2.0, -0.25);  // below it the model is zero
  std::vector<double> ref_low, ref_high, low, high;
  split(s.low_band, kDt, edge, ref_low, ref_high);
  for (std::size_t p = 0; p < kPoints; ++p) {
    split(point_series(s.field.u, p), kDt, edge, low, high);
    for (std::size_t k = 0; k < kSamples; k += 3)
      ASSERT_NEAR(low[k], ref_low[k], kFloatTolerance) << "point " << p << " sample " << k;
  }
  // And the shared band is not trivially empty.
  double power = 0;
  for (double x : ref_low) power += x * x;
  EXPECT_GT(power / kSamples, 0.05);
}

TEST(Field, HighBandIsUncorrelatedBetweenPoints) {
  const Step3Field s = make_step3_field(8);
  const double edge = kCutoffHz * std::pow(2.0, 0.25);  // above it only the model remains
  std::vector<std::vector<double>> u_high(kPoints), v(kPoints);
  std::vector<double> low;
  for (std::size_t p = 0; p < kPoints; ++p) {
    split(point_series(s.field.u, p), kDt, edge, low, u_high[p]);
    v[p] = point_series(s.field.v, p);
  }
  for (std::size_t p = 0; p < kPoints; ++p) {
    for (std::size_t q = p + 1; q < kPoints; ++q) {
      EXPECT_LT(std::fabs(correlation(u_high[p], u_high[q])), kMaxCorrelation) << p << "," << q;
      EXPECT_LT(std::fabs(correlation(v[p], v[q])), kMaxCorrelation) << p << "," << q;
    }
    EXPECT_LT(std::fabs(correlation(u_high[p], v[p])), kMaxCorrelation) << p;
  }
  // Whereas the full u series ARE correlated through the shared low band.
  EXPECT_GT(correlation(point_series(s.field.u, 0), point_series(s.field.u, 1)), 0.2);
}

TEST(Field, MeanIsAddedToUOnlyAndVMatchesEq11) {
  const SpectrumModel v_model = case1(ModelKind::kKaimalV);
  FieldOptions opt;
  opt.points = 64;
  opt.samples = 1024;
  opt.dt_s = 1.0;
  const auto f = synthesize_field(case1(ModelKind::kOlesen), v_model, opt);
  ASSERT_TRUE(f);
  double su = 0, sv = 0, svv = 0;
  for (float x : f->u) su += static_cast<double>(x);
  for (float x : f->v) {
    const auto d = static_cast<double>(x);
    sv += d;
    svv += d * d;
  }
  const auto count = static_cast<double>(f->u.size());
  EXPECT_NEAR(su / count, 3.81, 1e-4);  // every point's DC bin is zero
  EXPECT_NEAR(sv / count, 0.0, 1e-4);
  // Ensemble v variance against the in-band Kaimal v variance: 64 points, ~5 % scatter.
  double band = 0;
  for (std::size_t k = 1; k <= 512; ++k) band += v_model.psd(k / 1024.0) / 1024.0;
  constexpr double kVarianceTolerance = 0.1;
  EXPECT_NEAR(svv / count / band, 1.0, kVarianceTolerance);
}

TEST(Field, PointSeriesDependOnlyOnSeedAndPoint) {
  FieldOptions small;
  small.points = 3;
  small.samples = 512;
  small.seed = 99;
  FieldOptions big = small;
  big.points = 9;
  const auto a = synthesize_field(case1(ModelKind::kOlesen), case1(ModelKind::kKaimalV), small);
  const auto b = synthesize_field(case1(ModelKind::kOlesen), case1(ModelKind::kKaimalV), big);
  ASSERT_TRUE(a && b);
  for (std::size_t i = 0; i < a->u.size(); ++i) {
    ASSERT_EQ(a->u[i], b->u[i]);
    ASSERT_EQ(a->v[i], b->v[i]);
  }
  big.seed = 100;
  const auto c = synthesize_field(case1(ModelKind::kOlesen), case1(ModelKind::kKaimalV), big);
  EXPECT_NE(b->u, c->u);
}

TEST(Field, ScalingToGrassHeightScalesMeanAndFluctuationKeepingIntensity) {
  FieldOptions opt;
  opt.points = 4;
  opt.samples = 1024;
  auto f = synthesize_field(case1(ModelKind::kOlesen), case1(ModelKind::kKaimalV), opt);
  ASSERT_TRUE(f);
  const Field before = *f;
  constexpr double kAlpha = 0.22;  // suburban, Table 2
  scale_field_to_height(*f, 3.0, 0.3, kAlpha);
  const double ratio = std::pow(0.3 / 3.0, kAlpha);
  EXPECT_NEAR(f->mean_speed_ms, 3.81 * ratio, 1e-12);
  for (std::size_t i = 0; i < f->u.size(); i += 17) {
    EXPECT_NEAR(f->u[i], static_cast<double>(before.u[i]) * ratio, 1e-5);
    EXPECT_NEAR(f->v[i], static_cast<double>(before.v[i]) * ratio, 1e-5);
  }
}

TEST(Field, RejectsMismatchedInputs) {
  auto gen = FieldGenerator::create(4, 256);
  ASSERT_TRUE(gen);
  FieldOptions opt;
  opt.points = 4;
  opt.samples = 128;
  Field out;
  const SpectrumModel u = case1(ModelKind::kOlesen), v = case1(ModelKind::kKaimalV);
  EXPECT_EQ(gen->generate(u, v, opt, {}, out).error().code, SynthesisErrc::kSizeMismatch);
  opt.samples = 256;
  const std::vector<double> short_band(100, 0.0);
  EXPECT_EQ(gen->generate(u, v, opt, short_band, out).error().code, SynthesisErrc::kSizeMismatch);
  EXPECT_TRUE(gen->generate(u, v, opt, {}, out));
  EXPECT_FALSE(FieldGenerator::create(0, 256));
  EXPECT_FALSE(FieldGenerator::create(4, 255));
}

}  // namespace
}  // namespace windlog::wind
