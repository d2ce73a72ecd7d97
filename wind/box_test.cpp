// Turbulence boxes (wind/box.hpp): determinism and layout, the mean profile,
// the variance and per-point PSD of every component in octave bands, and the periodicity of a
// texture in both axes and of every box in time. Coherence, the embedding and the low band are
// box_coherence_test.cpp, box_embedding_test.cpp and box_lowband_test.cpp; spec validation is
// box_spec_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "wind/box.hpp"
#include "wind/box_spectra.hpp"
#include "wind/box_test_support.hpp"
#include "wind/coherence_test_support.hpp"

namespace windlog::wind {
namespace {

using testing::iec_box_spec;
using testing::make_box;
using testing::SeedSpread;

// 4 standard errors of the seed mean, as in field_coherence_test.cpp: a 6e-5 two-sided chance
// per comparison under a normal spread (1e-3 for a t of 15 degrees of freedom), fixed seeds.
constexpr double kStandardErrors = 4.0;
constexpr std::size_t kSeeds = 16;

BoxSpec small_spec(CoherenceKind kind = CoherenceKind::kIec) {
  return iec_box_spec(8, 8, 5.0, 5.0, 2048, 0.25, kind);
}

TEST(BoxLayout, SeriesAreDistinctAlignedRowsAndTheSeedFixesTheBox) {
  const BoxSpec spec = iec_box_spec(5, 3, 5.0, 4.0, 250, 0.2, CoherenceKind::kDavenport);
  std::vector<double> progress;
  auto a = generate_box(spec, 7, [&](double f) { progress.push_back(f); });
  ASSERT_TRUE(a);
  const Box& box = *a;
  EXPECT_TRUE(box.n1 == 5 && box.n2 == 3 && box.nt == 250 && box.components == 3);
  EXPECT_TRUE(box.periodic_time);
  EXPECT_GE(box.stride(), box.nt + 2);
  EXPECT_EQ(box.stride() % 16, 0u);
  const float* base = box.series(0, 0, 0);
  for (int c = 0; c < 3; ++c)
    for (std::size_t i2 = 0; i2 < 3; ++i2)
      for (std::size_t i1 = 0; i1 < 5; ++i1) {
        const float* s = box.series(c, i1, i2);
        // Distinct rows, one stride apart, axis 1 fastest, then axis 2, then the component.
        EXPECT_EQ(static_cast<std::size_t>(s - base), ((c * 3 + i2) * 5 + i1) * box.stride());
        // Every row has FFTW's alignment, so row 0's c2r plan serves all of them.
        EXPECT_EQ(FftwPlan<float>::alignment_of(const_cast<float*>(s)), 0);
      }
  ASSERT_FALSE(progress.empty());
  for (std::size_t i = 1; i < progress.size(); ++i) EXPECT_GE(progress[i], progress[i - 1]);
  EXPECT_DOUBLE_EQ(progress.back(), 1.0);

  auto same = generate_box(spec, 7), other = generate_box(spec, 8);
  ASSERT_TRUE(same && other);
  std::size_t differing = 0;
  for (int c = 0; c < 3; ++c)
    for (std::size_t i2 = 0; i2 < 3; ++i2)
      for (std::size_t i1 = 0; i1 < 5; ++i1) {
        EXPECT_EQ(
            std::memcmp(box.series(c, i1, i2), same->series(c, i1, i2), box.nt * sizeof(float)), 0);
        differing += std::memcmp(box.series(c, i1, i2), other->series(c, i1, i2),
                                 box.nt * sizeof(float)) != 0;
      }
  EXPECT_EQ(differing, 3u * 3u * 5u);  // another seed changes every series
}

// --- Mean profile ------------------------------------------------------------------------------

struct ProfileCase {
  BoxPlane plane;
  BoxProfile profile;
  double alpha, z0_m, z_bottom_m;
};

TEST(BoxProfile, MeanSpeedPerRowIsThePowerOrTheLogLaw) {
  const ProfileCase cases[] = {
      {BoxPlane::kVertical, BoxProfile::kPower, 0.2, 0.03, 20.0},
      {BoxPlane::kVertical, BoxProfile::kPower, 0.11, 0.03, 3.0},
      {BoxPlane::kVertical, BoxProfile::kLog, 0.2, 0.03, 20.0},
      {BoxPlane::kVertical, BoxProfile::kLog, 0.2, 0.5, 1.0},
      {BoxPlane::kHorizontal, BoxProfile::kPower, 0.2, 0.03, 0.0},
  };
  for (const ProfileCase& c : cases) {
    BoxSpec s = iec_box_spec(2, 12, 5.0, 10.0, 8, 0.25, CoherenceKind::kNone);
    s.plane = c.plane;
    s.profile = c.profile;
    s.profile_alpha = c.alpha;
    s.profile_roughness_m = c.z0_m;
    s.z_bottom_m = c.z_bottom_m;
    const Box box = make_box(s, 1);
    ASSERT_EQ(box.mean_u_ms.size(), 12u);
    EXPECT_EQ(box.mean_u_ms, box_mean_profile(s));
    const bool horizontal = c.plane == BoxPlane::kHorizontal;
    EXPECT_EQ(box.z_bottom_m, horizontal ? s.hub_height_m : c.z_bottom_m);
    EXPECT_EQ(box.plane, c.plane);
    for (std::size_t i2 = 0; i2 < 12; ++i2) {
      const double z = box.z_bottom_m + 10.0 * static_cast<double>(i2);
      EXPECT_DOUBLE_EQ(box.height_m(i2), z);
      const double u_hub = s.hub_speed_ms, z_hub = s.hub_height_m;
      const double expected = horizontal ? u_hub
                              : c.profile == BoxProfile::kPower
                                  ? u_hub * std::pow(z / z_hub, c.alpha)
                                  : u_hub * std::log(z / c.z0_m) / std::log(z_hub / c.z0_m);
      EXPECT_NEAR(box.mean_u_ms[i2], expected, 1e-12 * expected) << "row " << i2 << " at " << z;
    }
  }
}

// --- Variance and per-point PSD ----------------------------------------------------------------

struct SpectraCase {
  const char* name;
  CoherenceKind coherence;
  bool session;  // the session spectra instead of the IEC ones
};

BoxSpec spectra_spec(const SpectraCase& c) {
  BoxSpec s = small_spec(c.coherence);
  if (c.session) {
    SessionTurbulence t;
    t.olesen = kaimal_u_as_olesen();
    t.height_m = 10.0;
    t.mean_speed_ms = 8.0;
    t.sigma_ms = 1.2;
    const auto spectra = session_spectra(t);
    EXPECT_TRUE(spectra);
    if (spectra) set_session_spectra(*spectra, s);
  }
  return s;
}

const SpectraCase kSpectraCases[] = {
    {"iec_none", CoherenceKind::kNone, false},
    {"iec_iec", CoherenceKind::kIec, false},
    {"iec_davenport", CoherenceKind::kDavenport, false},
    {"session_davenport", CoherenceKind::kDavenport, true},
};

// The box does not rescale to sigma: the variance of every component is the discrete band
// variance sum_{k=1}^{nt/2} S(n_k) df (the sample variance's expectation, exactly, when nothing
// is clipped). Compared as the ratio to it, mean over seeds within 4 standard errors.
TEST(BoxStatistics, VariancePerComponentIsTheDiscreteBandVariance) {
  for (const SpectraCase& c : kSpectraCases) {
    const BoxSpec spec = spectra_spec(c);
    const double df = 1.0 / (static_cast<double>(spec.nt) * spec.dt_s);
    SeedSpread ratio[3];
    double target[3] = {0, 0, 0};
    for (int comp = 0; comp < 3; ++comp)
      for (std::size_t k = 1; k <= spec.nt / 2; ++k)
        target[comp] += spec.psd[comp](df * static_cast<double>(k)) * df;
    for (std::size_t seed = 1; seed <= kSeeds; ++seed) {
      const Box box = make_box(spec, seed);
      for (int comp = 0; comp < 3; ++comp) {
        EXPECT_LE(box.embedding[comp].clipped_fraction, 1e-6) << c.name;
        double ss = 0;
        for (std::size_t i2 = 0; i2 < box.n2; ++i2)
          for (std::size_t i1 = 0; i1 < box.n1; ++i1) {
            const float* x = box.series(comp, i1, i2);
            for (std::size_t t = 0; t < box.nt; ++t) ss += std::pow(static_cast<double>(x[t]), 2);
          }
        ratio[comp].values.push_back(ss / static_cast<double>(box.n1 * box.n2 * box.nt) /
                                     target[comp]);
      }
    }
    for (int comp = 0; comp < 3; ++comp) {
      // A lost sqrt or a factor 2 in the bin amplitude is far outside this.
      EXPECT_LT(ratio[comp].standard_error(), 0.15) << c.name << " component " << comp;
      EXPECT_NEAR(ratio[comp].mean(), 1.0, kStandardErrors * ratio[comp].standard_error())
          << c.name << " component " << comp << ": sigma^2 " << target[comp];
    }
  }
}

// The periodogram 2 |X_k|^2 / df of every point, summed over an octave's bins, over the model's
// sum over the same bins: its mean over points and seeds is 1 (the Nyquist bin, whose
// periodogram has another expectation, lies outside the last octave).
TEST(BoxStatistics, PerPointPsdMatchesTheModelInEveryOctave) {
  for (const SpectraCase& c : kSpectraCases) {
    const BoxSpec spec = spectra_spec(c);
    const double df = 1.0 / (static_cast<double>(spec.nt) * spec.dt_s);
    const auto bands = testing::octaves(df, 0.5 / spec.dt_s);
    ASSERT_EQ(bands.size(), 10u);
    std::vector<SeedSpread> ratio(3 * bands.size());
    for (std::size_t seed = 1; seed <= kSeeds; ++seed) {
      const Box box = make_box(spec, seed);
      for (int comp = 0; comp < 3; ++comp) {
        const testing::BoxSpectra x(box, comp);
        for (std::size_t b = 0; b < bands.size(); ++b) {
          double measured = 0, expected = 0;
          for (std::size_t k = 1; k + 1 < x.bins(); ++k) {
            const double n = x.bin_hz(k);
            if (n < bands[b].low_hz || n >= bands[b].high_hz) continue;
            expected += spec.psd[comp](n);
            for (std::size_t i2 = 0; i2 < box.n2; ++i2)
              for (std::size_t i1 = 0; i1 < box.n1; ++i1)
                measured += 2.0 * std::norm(x.at(i1, i2)[k]) / df;
          }
          ratio[comp * bands.size() + b].values.push_back(
              measured / static_cast<double>(box.n1 * box.n2) / expected);
        }
      }
    }
    for (int comp = 0; comp < 3; ++comp)
      for (std::size_t b = 0; b < bands.size(); ++b) {
        const SeedSpread& sp = ratio[comp * bands.size() + b];
        // The lowest octaves of a coherent box hold few independent values (a bin or two, the
        // points alike): a factor 2 in the bin power shows from the third octave up, 20 % from
        // the fifth.
        EXPECT_LT(sp.standard_error(), b < 2 ? 0.5 : b < 4 ? 0.15 : 0.05);
        EXPECT_NEAR(sp.mean(), 1.0, kStandardErrors * sp.standard_error())
            << c.name << " component " << comp << " [" << bands[b].low_hz << ", "
            << bands[b].high_hz << ") Hz";
      }
  }
}

// --- Periodicity -------------------------------------------------------------------------------

// Per seed, the mean square of the wrap-around increment and of a neighbour increment.
struct Increments {
  SeedSpread wrap, neighbour, difference;  // difference: wrap - neighbour, paired per seed
  void add(double w, double n) {
    wrap.values.push_back(w);
    neighbour.values.push_back(n);
    difference.values.push_back(w - n);
  }
  // The wrap-around pair is a pair of neighbours: the paired difference is 0 within its spread.
  void expect_neighbours(const char* what) const {
    EXPECT_NEAR(difference.mean(), 0.0, kStandardErrors * difference.standard_error())
        << what << ": wrap " << wrap.mean() << ", neighbours " << neighbour.mean();
  }
};

// The mean square of u(a) - u(b), a and b indices along axis 1 (or 2), over the other axis and
// time.
double mean_square_difference(const Box& box, bool along1, std::size_t a, std::size_t b) {
  double ss = 0;
  const std::size_t across = along1 ? box.n2 : box.n1;
  for (std::size_t j = 0; j < across; ++j) {
    const float* x = along1 ? box.series(0, a, j) : box.series(0, j, a);
    const float* y = along1 ? box.series(0, b, j) : box.series(0, j, b);
    for (std::size_t t = 0; t < box.nt; ++t) ss += std::pow(static_cast<double>(x[t] - y[t]), 2);
  }
  return ss / static_cast<double>(across * box.nt);
}

// A texture tiles: its last column neighbours its first along both axes, so the wrap-around
// increment has the variance of a neighbour increment. An open vertical box, where the same two
// columns are n1 - 1 spacings apart, shows that the comparison can tell: there the wrap
// increment is much the larger.
TEST(BoxTexture, TheHorizontalPlaneIsPeriodicInBothAxes) {
  BoxSpec spec = iec_box_spec(8, 10, 5.0, 4.0, 1024, 0.25, CoherenceKind::kIec);
  spec.plane = BoxPlane::kHorizontal;
  spec.components = 2;
  BoxSpec open = spec;
  open.plane = BoxPlane::kVertical;
  Increments axis[2], open_axis1;
  SeedSpread variance;  // of u, over points and time
  for (std::size_t seed = 1; seed <= kSeeds; ++seed) {
    const Box box = make_box(spec, seed);
    EXPECT_EQ(box.embedding[0].torus1, 8u);
    EXPECT_EQ(box.embedding[0].torus2, 10u);
    for (int ax = 0; ax < 2; ++ax) {
      const std::size_t n = ax == 0 ? box.n1 : box.n2;
      axis[ax].add(mean_square_difference(box, ax == 0, n - 1, 0),
                   mean_square_difference(box, ax == 0, 1, 0));
    }
    double ss = 0;
    for (std::size_t i2 = 0; i2 < box.n2; ++i2)
      for (std::size_t i1 = 0; i1 < box.n1; ++i1) {
        const float* x = box.series(0, i1, i2);
        for (std::size_t t = 0; t < box.nt; ++t) ss += std::pow(static_cast<double>(x[t]), 2);
      }
    variance.values.push_back(ss / static_cast<double>(box.n1 * box.n2 * box.nt));
    const Box line = make_box(open, seed);
    open_axis1.add(mean_square_difference(line, true, 7, 0),
                   mean_square_difference(line, true, 1, 0));
  }
  axis[0].expect_neighbours("axis 1 (y)");
  axis[1].expect_neighbours("axis 2 (x)");
  // Coherent neighbours: their increment is well below that of independent points, 2 sigma^2,
  // and that of points 7 spacings apart, so a seam would show.
  EXPECT_LT(axis[0].neighbour.mean(), 0.5 * 2.0 * variance.mean());
  EXPECT_GT(open_axis1.difference.mean(), kStandardErrors * open_axis1.difference.standard_error());
  EXPECT_GT(open_axis1.difference.mean(), 0.5 * open_axis1.neighbour.mean());
}

// Every box is periodic in time (one inverse FFT per series): step nt - 1 to step 0 is one step.
TEST(BoxTexture, EveryBoxIsPeriodicInTime) {
  const BoxSpec spec = small_spec(CoherenceKind::kDavenport);
  Increments steps[3];
  for (std::size_t seed = 1; seed <= kSeeds; ++seed) {
    const Box box = make_box(spec, seed);
    for (int comp = 0; comp < 3; ++comp) {
      double wrap = 0, neighbour = 0;
      for (std::size_t i2 = 0; i2 < box.n2; ++i2)
        for (std::size_t i1 = 0; i1 < box.n1; ++i1) {
          const float* x = box.series(comp, i1, i2);
          wrap += std::pow(static_cast<double>(x[box.nt - 1] - x[0]), 2);
          neighbour += std::pow(static_cast<double>(x[1] - x[0]), 2);
        }
      steps[comp].add(wrap, neighbour);
    }
  }
  for (int comp = 0; comp < 3; ++comp) steps[comp].expect_neighbours("time");
}

}  // namespace
}  // namespace windlog::wind
