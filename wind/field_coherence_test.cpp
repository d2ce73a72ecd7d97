// The coherent field (wind/field.hpp with FieldOptions::coherence): the sample coherence of the
// synthesized lines matches the model, per-point spectra and variance are those of the
// independent field, the periodic domain is coherent across its seam, and kNone is the
// independent field bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "wind/coherence.hpp"
#include "wind/coherence_test_support.hpp"
#include "wind/field.hpp"
#include "wind/paper_cases.hpp"
#include "wind/synthesis.hpp"

namespace windlog::wind {
namespace {

constexpr std::size_t kPoints = 32;
constexpr std::size_t kSamples = 2048;
constexpr double kDt = 0.1;
constexpr double kSpacingM = 0.5;
constexpr std::size_t kSeeds = 16;
// 4 standard errors of the seed mean: a 6e-5 two-sided chance per comparison under a normal
// spread, so the ~100 comparisons of a test pass by chance with probability > 99 %.
constexpr double kStandardErrors = 4.0;
// And the spread must be small enough for the comparison to mean something: a decay off by a
// quarter moves the band coherence by 0.05-0.1 where it lies between 0.2 and 0.8.
constexpr double kMaxStandardError = 0.05;

SpectrumModel case1(ModelKind kind) {
  return paper_case_model(*paper_case_by_name("case1"), kind);
}

FieldOptions options(CoherenceKind kind, LateralDomain lateral = LateralDomain::kLine) {
  FieldOptions o;
  o.points = kPoints;
  o.samples = kSamples;
  o.dt_s = kDt;
  o.spacing_m = kSpacingM;
  o.target_sigma_u_ms = 1.1;
  o.coherence.kind = kind;
  o.lateral = lateral;
  return o;
}

std::vector<std::vector<double>> rows(const std::vector<float>& c) {
  std::vector<std::vector<double>> out(kPoints);
  for (std::size_t p = 0; p < kPoints; ++p)
    out[p].assign(c.begin() + static_cast<std::ptrdiff_t>(p * kSamples),
                  c.begin() + static_cast<std::ptrdiff_t>((p + 1) * kSamples));
  return out;
}

class FieldCoherence : public ::testing::TestWithParam<CoherenceKind> {};

INSTANTIATE_TEST_SUITE_P(Models, FieldCoherence,
                         ::testing::Values(CoherenceKind::kDavenport, CoherenceKind::kIec),
                         [](const auto& param_info) {
                           return std::string(coherence_kind_name(param_info.param));
                         });

TEST_P(FieldCoherence, SampleCoherenceMatchesTheModelAtOneToEightSpacings) {
  const FieldOptions opt = options(GetParam());
  const SpectrumModel models[2] = {case1(ModelKind::kOlesen), case1(ModelKind::kKaimalV)};
  const std::size_t separations[] = {1, 2, 4, 8};
  const double df = 1.0 / (kSamples * kDt);
  const auto bands = testing::octaves(4 * df, 0.5 / kDt);
  ASSERT_EQ(bands.size(), 8u);
  auto gen = FieldGenerator::create(kPoints, kSamples);
  ASSERT_TRUE(gen);
  // [component][separation][band] over seeds.
  std::vector<testing::SeedSpread> spread(2 * 4 * bands.size());
  Field f;
  for (std::size_t seed = 0; seed < kSeeds; ++seed) {
    FieldOptions o = opt;
    o.seed = 900 + seed;
    ASSERT_TRUE(gen->generate(models[0], models[1], o, {}, f));
    EXPECT_EQ(f.embedding[0].clipped + f.embedding[1].clipped, 0u);
    EXPECT_EQ(f.torus_points, embedding_size(kPoints, LateralDomain::kLine));
    for (int c = 0; c < 2; ++c) {
      const testing::LineSpectra spectra(rows(c == 0 ? f.u : f.v), kDt, kSamples, false);
      for (std::size_t s = 0; s < 4; ++s)
        for (std::size_t b = 0; b < bands.size(); ++b)
          spread[(c * 4 + s) * bands.size() + b].values.push_back(
              spectra.coherence(separations[s], bands[b], false));
    }
  }
  const testing::LineSpectra grid(rows(f.u), kDt, kSamples, false);  // only its bin frequencies
  for (int c = 0; c < 2; ++c) {
    for (std::size_t s = 0; s < 4; ++s) {
      const double d = static_cast<double>(separations[s]) * kSpacingM;
      for (std::size_t b = 0; b < bands.size(); ++b) {
        const double expected = grid.expected(
            bands[b], [&](double n) { return models[c].psd(n); },
            [&](double n) {
              return coherence(opt.coherence, c, d, n, models[0].mean_speed_ms, models[0].height_m);
            });
        const testing::SeedSpread& sp = spread[(c * 4 + s) * bands.size() + b];
        EXPECT_LT(sp.standard_error(), kMaxStandardError);
        EXPECT_NEAR(sp.mean(), expected, kStandardErrors * sp.standard_error())
            << (c == 0 ? "u" : "v") << " at " << d << " m, [" << bands[b].low_hz << ", "
            << bands[b].high_hz << ") Hz";
      }
    }
  }
}

// Per point, the coherent field is the independent one: the same Eq. 10 bin variances, hence
// the same PSD in every octave and the same variance. Compared through the seed mean of the
// point-averaged band power over its expectation, with 4 standard errors of that mean.
TEST_P(FieldCoherence, PerPointPsdAndVarianceAreThoseOfTheIndependentField) {
  for (LateralDomain lateral : {LateralDomain::kLine, LateralDomain::kPeriodic}) {
    const FieldOptions opt = options(GetParam(), lateral);
    const SpectrumModel u_model = case1(ModelKind::kOlesen), v_model = case1(ModelKind::kKaimalV);
    const SpectrumModel u_scaled = *scale_model_to_sigma(u_model, 1.1, {}, kSamples, kDt);
    const double df = 1.0 / (kSamples * kDt);
    auto bands = testing::octaves(df, 0.5 / kDt);
    bands.push_back({df, 0.5 / kDt + df});  // the whole band: the variance
    auto gen = FieldGenerator::create(kPoints, kSamples);
    ASSERT_TRUE(gen);
    std::vector<testing::SeedSpread> ratio(2 * bands.size());
    Field f;
    for (std::size_t seed = 0; seed < kSeeds; ++seed) {
      FieldOptions o = opt;
      o.seed = 40 + seed;
      ASSERT_TRUE(gen->generate(u_model, v_model, o, {}, f));
      for (int c = 0; c < 2; ++c) {
        const SpectrumModel& m = c == 0 ? u_scaled : v_model;
        const testing::LineSpectra spectra(rows(c == 0 ? f.u : f.v), kDt, kSamples, false);
        for (std::size_t b = 0; b < bands.size(); ++b) {
          // Zero separation: the mean |X_k|^2 over points against the model's, as a ratio.
          double measured = 0, expected = 0;
          for (std::size_t k = 1; k <= kSamples / 2; ++k) {
            const double n = spectra.bin_hz(k);
            if (n < bands[b].low_hz || n >= bands[b].high_hz) continue;
            expected += m.psd(n) * df * (k == kSamples / 2 ? 1.0 : 0.5);
          }
          measured = spectra.power(bands[b]) / (kSamples * static_cast<double>(kSamples));
          ratio[c * bands.size() + b].values.push_back(measured / expected / kPoints);
        }
      }
    }
    for (int c = 0; c < 2; ++c) {
      for (std::size_t b = 0; b < bands.size(); ++b) {
        const testing::SeedSpread& sp = ratio[c * bands.size() + b];
        EXPECT_NEAR(sp.mean(), 1.0, kStandardErrors * sp.standard_error())
            << (c == 0 ? "u" : "v") << " [" << bands[b].low_hz << ", " << bands[b].high_hz
            << ") Hz, " << lateral_domain_name(lateral);
      }
    }
  }
}

// On a periodic domain the last point neighbours the first: their coherence is that of one
// spacing. On a line they are (M - 1) spacings apart, which the line's pairs show too.
TEST(FieldCoherencePeriodic, TheSeamIsOneSpacingAndTheFieldTiles) {
  const SpectrumModel u_model = case1(ModelKind::kOlesen), v_model = case1(ModelKind::kKaimalV);
  auto gen = FieldGenerator::create(kPoints, kSamples);
  ASSERT_TRUE(gen);
  const double df = 1.0 / (kSamples * kDt);
  const testing::Band band{4 * df, 0.1};  // where one spacing is strongly coherent
  testing::SeedSpread seam, neighbours, line_ends;
  Field f;
  for (std::size_t seed = 0; seed < kSeeds; ++seed) {
    for (LateralDomain lateral : {LateralDomain::kPeriodic, LateralDomain::kLine}) {
      FieldOptions o = options(CoherenceKind::kDavenport, lateral);
      o.seed = 70 + seed;
      ASSERT_TRUE(gen->generate(u_model, v_model, o, {}, f));
      auto r = rows(f.u);
      std::vector<std::vector<double>> ends = {r[kPoints - 1], r[0]};
      const testing::LineSpectra pair(ends, kDt, kSamples, false);
      if (lateral == LateralDomain::kPeriodic) {
        EXPECT_EQ(f.torus_points, kPoints);
        seam.values.push_back(pair.coherence(1, band, false));
        neighbours.values.push_back(
            testing::LineSpectra(r, kDt, kSamples, false).coherence(1, band, false));
      } else {
        line_ends.values.push_back(pair.coherence(1, band, false));
      }
    }
  }
  EXPECT_NEAR(seam.mean(), neighbours.mean(),
              kStandardErrors * std::hypot(seam.standard_error(), neighbours.standard_error()));
  const double far =
      std::exp(-kDefaultDavenportDecayU * 0.1 * (kPoints - 1) * kSpacingM / u_model.mean_speed_ms);
  EXPECT_GT(neighbours.mean(), 0.8);
  EXPECT_LT(line_ends.mean(), neighbours.mean() - 0.5);
  EXPECT_GE(line_ends.mean(), -kStandardErrors * line_ends.standard_error() - far);
}

TEST(FieldCoherenceNone, IsTheIndependentFieldBitForBit) {
  const SpectrumModel u_model = case1(ModelKind::kOlesen), v_model = case1(ModelKind::kKaimalV);
  FieldOptions plain = options(CoherenceKind::kNone);
  FieldOptions none = plain;
  none.lateral = LateralDomain::kPeriodic;  // ignored without coherence
  none.coherence.decay_u = 3.0;
  plain.seed = none.seed = 5;
  FieldOptions defaults;  // coherence off unless asked for
  EXPECT_EQ(defaults.coherence.kind, CoherenceKind::kNone);
  auto a = synthesize_field(u_model, v_model, plain);
  auto b = synthesize_field(u_model, v_model, none);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->u, b->u);
  EXPECT_EQ(a->v, b->v);
  EXPECT_EQ(b->torus_points, 0u);
  FieldOptions on = plain;
  on.coherence.kind = CoherenceKind::kDavenport;
  auto c = synthesize_field(u_model, v_model, on);
  ASSERT_TRUE(c);
  EXPECT_NE(a->u, c->u);
}

TEST(FieldCoherenceNone, RejectsBadDecayAndSpacing) {
  const SpectrumModel u_model = case1(ModelKind::kOlesen), v_model = case1(ModelKind::kKaimalV);
  FieldOptions o = options(CoherenceKind::kDavenport);
  o.coherence.decay_v = -1.0;
  EXPECT_EQ(synthesize_field(u_model, v_model, o).error().code, SynthesisErrc::kInvalidModel);
  o.coherence.decay_v = std::nan("");
  EXPECT_FALSE(synthesize_field(u_model, v_model, o));
  o = options(CoherenceKind::kDavenport);
  o.spacing_m = 0.0;
  EXPECT_FALSE(synthesize_field(u_model, v_model, o));
}

}  // namespace
}  // namespace windlog::wind
