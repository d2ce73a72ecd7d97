// The streamed field is coherent across the wind: windlogd without a meter streams the default
// model's high band on its 64 points 0.5 m apart with Davenport coherence (the default). A
// client that reads frames as docs/protocol.md says, one column of 64 rows on the points, must
// see the model's coherence at 1, 2, 4 and 8 spacings in octave bands, for u and v. The
// reference is the estimator's mean over seeds on the same generator configuration as the
// daemon's (which carries the estimator's small leakage bias of a 17 s record; that mean's
// agreement with the model over long records is wind/stream_coherence_test.cpp's), and the
// tolerance 4 standard deviations of one realisation, measured over the same seeds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "daemon/config.hpp"
#include "daemon/live_model.hpp"
#include "protocol/field_frame.hpp"
#include "tests/column_series.hpp"
#include "tests/harness.hpp"
#include "wind/coherence.hpp"
#include "wind/coherence_test_support.hpp"
#include "wind/stream.hpp"

namespace windlog::tests {
namespace {

constexpr double kRateHz = 60;          // = field.rate_hz: every generator step is streamed
constexpr std::size_t kSamples = 1024;  // 17 s per point
constexpr std::size_t kPoints = 64;     // field.points; rows at spacing_m are the points
constexpr double kSpacingM = 0.5;       // field.spacing_m
constexpr double kLowcutHz = 0.05;      // field.lowcut_hz
constexpr double kMaxGapFraction = 0.01;
constexpr std::size_t kReferenceSeeds = 8;
constexpr double kDeviations = 4.0;
constexpr std::size_t kSeparations[] = {1, 2, 4, 8};

using Lines = std::vector<std::vector<double>>;

TEST(DaemonCoherence, StreamedFramesAreCoherentAcrossTheWindAsTheModelSays) {
  TempDir tmp;
  Station st;
  ASSERT_TRUE(st.start(tmp.path(), {}, {"--field.seed", "11"}, /*with_sim=*/false))
      << st.daemon_log();
  WsClient c;
  ASSERT_TRUE(c.connect(st.port));
  const auto hello = c.read_json("hello", 3s);
  ASSERT_TRUE(hello);
  const auto& advertised = (*hello)["field"]["coherence"];
  EXPECT_EQ(advertised["model"], "davenport") << hello->dump();
  EXPECT_EQ(advertised["decay_u"], 10.0);
  EXPECT_EQ(advertised["decay_v"], 6.5);
  EXPECT_EQ(advertised["lateral"], "line");
  ASSERT_TRUE(c.send(R"({"type":"subscribe","grid":{"nx":1,"ny":64,"dx_m":1,"dy_m":0.5},)"
                     R"("rate_hz":60,"height_m":3,"components":["u","v"]})"));
  ASSERT_TRUE(c.read_json("subscribed", 3s));
  ColumnSeries streamed;
  ASSERT_NO_FATAL_FAILURE(read_column_series(c, kPoints, kSamples, streamed));
  ASSERT_GE(static_cast<double>(streamed.received), kSamples * (1 - kMaxGapFraction))
      << "too many gaps";
  const Lines& u = streamed.u;
  const Lines& v = streamed.v;
  ASSERT_EQ(v.size(), kPoints);

  const auto model = meterless_station_model();
  const wind::CoherenceModel coherence{wind::CoherenceKind::kDavenport,
                                       wind::kDefaultDavenportDecayU,
                                       wind::kDefaultDavenportDecayV};
  const auto bands = wind::testing::octaves(0.25, 4.0);
  const double dt_s = 1.0 / kRateHz;

  // The estimator's spread for one realisation, on the daemon's generator configuration.
  wind::StreamGenerator::Config gc;
  gc.points = kPoints;
  gc.dt_s = dt_s;
  gc.block_samples = wind::StreamGenerator::recommended_block_samples(dt_s, kLowcutHz);
  gc.hop_samples = 1024;  // the daemon's coherent hop (daemon/live_field.cpp)
  gc.lowcut_hz = kLowcutHz;
  gc.coherence = coherence;
  gc.spacing_m = kSpacingM;
  std::vector<wind::testing::SeedSpread> spread(2 * 4 * bands.size());
  std::vector<float> su(kSamples * kPoints), sv(su.size());
  for (std::size_t seed = 0; seed < kReferenceSeeds; ++seed) {
    gc.seed = 100 + seed;
    auto g = wind::StreamGenerator::create(gc, model.u, model.v);
    ASSERT_TRUE(g);
    ASSERT_TRUE(g->next(kSamples, su, sv));
    for (int comp = 0; comp < 2; ++comp) {
      Lines lines(kPoints, std::vector<double>(kSamples));
      for (std::size_t k = 0; k < kSamples; ++k)
        for (std::size_t p = 0; p < kPoints; ++p)
          lines[p][k] = static_cast<double>((comp == 0 ? su : sv)[k * kPoints + p]);
      const wind::testing::LineSpectra spectra(lines, dt_s, kSamples, true);
      for (std::size_t s = 0; s < 4; ++s)
        for (std::size_t b = 0; b < bands.size(); ++b)
          spread[(comp * 4 + s) * bands.size() + b].values.push_back(
              spectra.coherence(kSeparations[s], bands[b], false));
    }
  }

  for (int comp = 0; comp < 2; ++comp) {
    const wind::testing::LineSpectra spectra(comp == 0 ? u : v, dt_s, kSamples, true);
    const wind::SpectrumModel& m = comp == 0 ? model.u : model.v;
    for (std::size_t s = 0; s < 4; ++s) {
      const double d = static_cast<double>(kSeparations[s]) * kSpacingM;
      for (std::size_t b = 0; b < bands.size(); ++b) {
        const double expected = spectra.expected(
            bands[b],
            [&](double n) {
              const double w =
                  wind::crossover_high_weight(n, kLowcutHz, wind::Crossover::kButterworth2);
              return m.psd(n) * w * w;
            },
            [&](double n) {
              return wind::coherence(coherence, comp, d, n, model.u.mean_speed_ms, 3.0);
            });
        const auto& sp = spread[(comp * 4 + s) * bands.size() + b];
        const auto seeds = static_cast<double>(kReferenceSeeds);
        const double sd = sp.standard_error() * std::sqrt(seeds);
        const double measured = spectra.coherence(kSeparations[s], bands[b], false);
        std::printf(
            "%s %4.1f m [%4.2f, %4.2f) Hz: streamed %.3f reference %.3f model %.3f "
            "(sd %.3f)\n",
            comp == 0 ? "u" : "v", d, bands[b].low_hz, bands[b].high_hz, measured, sp.mean(),
            expected, sd);
        // Power: where the model is strongly coherent, independent points (0) would fail.
        if (s == 0 && b == 0) {
          EXPECT_GT(expected - kDeviations * sd, 0.2);
        }
        EXPECT_NEAR(measured, sp.mean(), kDeviations * sd * std::sqrt(1 + 1 / seeds))
            << (comp == 0 ? "u" : "v") << " at " << d << " m, [" << bands[b].low_hz << ", "
            << bands[b].high_hz << ") Hz";
      }
    }
  }
}

}  // namespace
}  // namespace windlog::tests
