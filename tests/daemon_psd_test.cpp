// The streamed high band has the model's spectrum: windlogd without a meter keeps the
// configured default model and a constant low band, so the u streamed at one grid point is the
// model's turbulence above the low-band cut-off. Its periodogram, averaged over the 64
// lateral points and over octaves, must match the model's S(n) times the crossover weight
// within 15 % per octave. The points are made independent (field.coherence = none) so that
// the 64 average well in 17 s; with coherence the per-point spectrum is the same (tested in
// wind/field_coherence_test.cpp and, streamed, in daemon_coherence_test.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "daemon/config.hpp"
#include "daemon/live_model.hpp"
#include "protocol/field_frame.hpp"
#include "tests/column_series.hpp"
#include "tests/harness.hpp"
#include "wind/lowband.hpp"
#include "wind/psd.hpp"

namespace windlog::tests {
namespace {

constexpr double kOctaveTolerance = 0.15;  // streamed PSD per octave within 15 % of the model
constexpr double kRateHz = 60;             // = field.rate_hz: every generator step is streamed
constexpr std::size_t kSamples = 1024;     // 17 s per point
constexpr int kPoints = 64;                // field.points; rows at spacing_m are the points
constexpr double kLowcutHz = 0.05;         // field.lowcut_hz
constexpr double kFirstOctaveHz = 0.25;    // >= 4 periodogram bins per point per octave
constexpr double kMaxGapFraction = 0.01;   // ticks the hub may skip on a loaded machine

TEST(DaemonPsd, StreamedTurbulenceMatchesTheModelPerOctave) {
  TempDir tmp;
  Station st;
  ASSERT_TRUE(st.start(tmp.path(), {}, {"--field.seed", "7", "--field.coherence", "none"},
                       /*with_sim=*/false))
      << st.daemon_log();
  WsClient c;
  ASSERT_TRUE(c.connect(st.port));
  // One column at x = 0; row j at y = j * spacing is lateral point j exactly. Sensor height,
  // so no power-law scaling.
  ASSERT_TRUE(c.send(R"({"type":"subscribe","grid":{"nx":1,"ny":64,"dx_m":1,"dy_m":0.5},)"
                     R"("rate_hz":60,"height_m":3,"components":["u"]})"));
  ASSERT_TRUE(c.read_json("subscribed", 3s));

  ColumnSeries streamed;
  ASSERT_NO_FATAL_FAILURE(read_column_series(c, kPoints, kSamples, streamed));
  EXPECT_TRUE(streamed.default_model);
  ASSERT_GE(static_cast<double>(streamed.received), kSamples * (1 - kMaxGapFraction))
      << "too many gaps";
  const auto& series = streamed.u;

  wind::Periodogram periodogram(kSamples, /*hann=*/true);
  const double dt_s = 1.0 / kRateHz;
  std::vector<double> mean_psd;
  std::vector<double> freq;
  for (const auto& s : series) {
    const auto est = periodogram.compute(s, dt_s);
    if (mean_psd.empty()) {
      mean_psd.assign(est.psd.size(), 0.0);
      freq = est.freq_hz;
    }
    for (std::size_t i = 0; i < est.psd.size(); ++i) mean_psd[i] += est.psd[i] / kPoints;
  }

  // The daemon's default model (case1 at 3 m, suburban) and the generator's high-band weight.
  const auto model = meterless_station_model();
  int octaves = 0;
  for (double lo = kFirstOctaveHz; 2 * lo <= kRateHz / 2; lo *= 2) {
    double measured = 0, expected = 0;
    for (std::size_t i = 0; i < freq.size(); ++i) {
      if (freq[i] < lo || freq[i] >= 2 * lo) continue;
      const double w =
          wind::crossover_high_weight(freq[i], kLowcutHz, wind::Crossover::kButterworth2);
      measured += mean_psd[i];
      expected += model.u.psd(freq[i]) * w * w;
    }
    ++octaves;
    std::printf("octave %6.2f-%6.2f Hz: measured/model = %.3f\n", lo, 2 * lo, measured / expected);
    EXPECT_NEAR(measured / expected, 1.0, kOctaveTolerance)
        << "octave " << lo << "-" << 2 * lo << " Hz";
  }
  EXPECT_GE(octaves, 6);
}

}  // namespace
}  // namespace windlog::tests
