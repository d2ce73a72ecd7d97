// The coherence factorisations behind wind/box.hpp: the 2-D circulant embedding
// (wind/box_embedding.hpp) against a brute-force 2-D DFT of its torus row, its clipping of long
// ranges, the exact Cholesky factor (wind/box_exact.hpp) against the coherence matrix, and the
// clipped fraction generate_box() reports for a long-range box that needs the exact path.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "wind/box.hpp"
#include "wind/box_embedding.hpp"
#include "wind/box_exact.hpp"
#include "wind/box_test_support.hpp"
#include "wind/coherence.hpp"

namespace windlog::wind {
namespace {

using detail::BoxEmbedding;
using detail::ExactCoherence;

struct Torus {
  std::size_t n1, n2;
  bool periodic1, periodic2;
  std::size_t p1, p2;  // the torus the rule gives
};

// lambda(q1, q2) = sum_j sum_l coh(r_jl) e^{-2 pi i (q1 j / P1 + q2 l / P2)} with circular
// distances, summed term by term (real: the row is even in j and l).
std::vector<double> brute_force(const Torus& t, double d1, double d2, double decay) {
  std::vector<double> lambda(t.p1 * t.p2, 0.0);
  for (std::size_t q2 = 0; q2 < t.p2; ++q2)
    for (std::size_t q1 = 0; q1 < t.p1; ++q1) {
      std::complex<double> sum = 0;
      for (std::size_t l = 0; l < t.p2; ++l)
        for (std::size_t j = 0; j < t.p1; ++j) {
          const double y = d1 * static_cast<double>(std::min(j, t.p1 - j));
          const double z = d2 * static_cast<double>(std::min(l, t.p2 - l));
          const double phase = 2.0 * std::numbers::pi *
                               (static_cast<double>(q1 * j) / static_cast<double>(t.p1) +
                                static_cast<double>(q2 * l) / static_cast<double>(t.p2));
          sum += std::exp(-decay * std::hypot(y, z)) * std::polar(1.0, -phase);
        }
      EXPECT_NEAR(sum.imag(), 0.0, 1e-9);
      lambda[q2 * t.p1 + q1] = sum.real();
    }
  return lambda;
}

TEST(BoxEmbedding, EigenvaluesAreTheTwoDimensionalDftOfTheTorusRow) {
  const Torus tori[] = {
      {6, 8, true, true, 6, 8},   {10, 4, true, true, 10, 4},  {1, 8, false, true, 1, 8},
      {8, 1, true, false, 8, 1},  {4, 5, false, false, 6, 8},  {6, 3, false, false, 10, 4},
      {1, 5, false, false, 1, 8}, {9, 1, false, false, 16, 1}, {12, 2, false, true, 24, 2},
  };
  int with_negatives = 0;  // cases that exercise the clipping
  for (const Torus& t : tori)
    for (double decay : {0.8, 0.15, 0.01}) {  // short range to long (negative eigenvalues)
      const double d1 = 1.5, d2 = 2.5;
      BoxEmbedding e(t.n1, t.n2, d1, d2, t.periodic1, t.periodic2);
      ASSERT_TRUE(e.ok());
      ASSERT_EQ(e.torus1(), t.p1);
      ASSERT_EQ(e.torus2(), t.p2);
      ASSERT_EQ(BoxEmbedding::torus_size(t.n1, t.periodic1), t.p1);
      EXPECT_EQ(e.quarter1(), t.p1 / 2 + 1);
      EXPECT_EQ(e.quarter2(), t.p2 / 2 + 1);
      std::vector<double> quarter(e.quarter1() * e.quarter2(), -1.0);
      const double clipped = e.eigenvalues(decay, quarter);
      const std::vector<double> lambda = brute_force(t, d1, d2, decay);
      double negative = 0, total = 0;
      for (double l : lambda) {
        total += l;
        negative += std::max(-l, 0.0);
      }
      // total = P1 P2 coh(0) = P1 P2; rounding of a sum of P1 P2 terms of size <= 1.
      const double tol = 1e-12 * static_cast<double>(t.p1 * t.p2);
      for (std::size_t q2 = 0; q2 < t.p2; ++q2)
        for (std::size_t q1 = 0; q1 < t.p1; ++q1) {
          // Even in both q: the quarter holds every eigenvalue.
          const double got =
              quarter[std::min(q2, t.p2 - q2) * e.quarter1() + std::min(q1, t.p1 - q1)];
          EXPECT_NEAR(got, std::max(lambda[q2 * t.p1 + q1], 0.0), tol)
              << t.n1 << "x" << t.n2 << " decay " << decay << " at (" << q1 << ", " << q2 << ")";
        }
      EXPECT_NEAR(total, static_cast<double>(t.p1 * t.p2), tol);
      EXPECT_NEAR(clipped, negative / total, 1e-12) << t.n1 << "x" << t.n2 << " decay " << decay;
      with_negatives += negative > 1e-9 * total;
    }
  EXPECT_GT(with_negatives, 3);
}

TEST(BoxEmbedding, ClipsNothingAtShortRangeAndSomethingAtLongRange) {
  BoxEmbedding e(8, 8, 1.0, 1.0, false, false);
  std::vector<double> quarter(e.quarter1() * e.quarter2());
  // Range 1/3 m: the row's off-diagonal sum, about 8 e^-3 over the nearest shells, is below 1,
  // so the block-circulant is diagonally dominant and every eigenvalue positive.
  EXPECT_EQ(e.eigenvalues(3.0, quarter), 0.0);
  for (double l : quarter) EXPECT_GT(l, 0.0);
  // Range 100 m on a 14 x 14 m torus: the 2-D row is far from embeddable.
  const double clipped = e.eigenvalues(0.01, quarter);
  EXPECT_GT(clipped, 1e-3);
  EXPECT_LT(clipped, 1.0);
  for (double l : quarter) EXPECT_GE(l, 0.0);  // the negative ones are set to 0
  // A single point: lambda = 1.
  BoxEmbedding one(1, 1, 1.0, 1.0, false, false);
  std::vector<double> single(1, 0.0);
  EXPECT_EQ(one.eigenvalues(0.01, single), 0.0);
  EXPECT_EQ(single[0], 1.0);
}

// L from its columns L e_j (colour() of unit noise) and L L^T against C_ij = exp(-k r_ij).
// colour() returns floats, so L comes back rounded to float: each entry within 2^-24 relative,
// and as every row of L has unit norm (C_ii = 1), |(L L^T)_ij - C_ij| <= 2 2^-24 + rounding of
// the sum, below 2e-7 (Cauchy-Schwarz), where a double-precision check would allow 1e-10.
TEST(BoxExact, CholeskyFactorReproducesTheCoherenceMatrix) {
  struct Grid {
    std::size_t n1, n2;
    double d1, d2, decay;
  };
  const Grid grids[] = {{5, 4, 1.5, 2.0, 0.3}, {1, 7, 1.0, 3.0, 0.02}, {6, 6, 5.0, 5.0, 0.004}};
  for (const Grid& g : grids) {
    ExactCoherence exact(g.n1, g.n2, g.d1, g.d2);
    const std::size_t n = exact.points();
    ASSERT_EQ(n, g.n1 * g.n2);
    ASSERT_TRUE(exact.factor(g.decay));
    std::vector<double> l(n * n);  // l[i * n + j] = L_ij
    std::vector<float> z(2 * n);
    std::vector<std::complex<float>> out(n), scaled(n);
    for (std::size_t j = 0; j < n; ++j) {
      std::fill(z.begin(), z.end(), 0.0f);
      z[2 * j] = 1.0f;      // the real part colours column j ...
      z[2 * j + 1] = 2.0f;  // ... and the imaginary part, independently, twice it
      exact.colour(z, 1.0, out);
      exact.colour(z, 0.5, scaled);
      for (std::size_t i = 0; i < n; ++i) {
        l[i * n + j] = static_cast<double>(out[i].real());
        EXPECT_NEAR(static_cast<double>(out[i].imag()), 2.0 * l[i * n + j], 1e-6);
        EXPECT_NEAR(static_cast<double>(scaled[i].real()), 0.5 * l[i * n + j], 1e-7);
        if (i < j) {
          EXPECT_EQ(out[i], std::complex<float>(0.0f, 0.0f));  // lower triangular
        }
      }
    }
    double worst = 0;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j) {
        const double dy = g.d1 * (static_cast<double>(i % g.n1) - static_cast<double>(j % g.n1));
        const double dz = g.d2 * (static_cast<double>(i / g.n1) - static_cast<double>(j / g.n1));
        double llt = 0;
        for (std::size_t k = 0; k < n; ++k) llt += l[i * n + k] * l[j * n + k];
        worst = std::max(worst, std::fabs(llt - std::exp(-g.decay * std::hypot(dy, dz))));
      }
    EXPECT_LT(worst, 2e-7) << g.n1 << "x" << g.n2;
  }
  // k = 0: every point is the same, C is all ones and singular; factor() says so.
  ExactCoherence flat(3, 3, 1.0, 1.0);
  EXPECT_FALSE(flat.factor(0.0));
}

// A long-range case like the benchmark's (IEC class B, U 15 m/s, 90 m hub, 5 m spacing), small
// enough to be quick: the embedding alone would clip much of the lowest bins' variance, and the
// exact path keeps the reported clipped fraction at (nearly) 0.
TEST(BoxExact, ALongRangeBoxReportsNoClippedVariance) {
  const BoxSpec spec = testing::iec_box_spec(9, 9, 5.0, 5.0, 2048, 0.25, CoherenceKind::kIec);
  const double df = 1.0 / (static_cast<double>(spec.nt) * spec.dt_s);
  // What the embedding alone would lose, weighted as the report weighs it (by S_k df).
  BoxEmbedding e(9, 9, 5.0, 5.0, false, false);
  std::vector<double> quarter(e.quarter1() * e.quarter2());
  double lost = 0, variance = 0;
  for (std::size_t k = 1; k <= spec.nt / 2; ++k) {
    const double n = df * static_cast<double>(k);
    const double a = coherence_decay_per_spacing(spec.coherence[0], 0, 1.0, n, spec.hub_speed_ms,
                                                 spec.hub_height_m);
    const double w = spec.psd[0](n);
    lost += w * e.eigenvalues(a, quarter);
    variance += w;
  }
  EXPECT_GT(lost / variance, 1e-3);  // the case needs the exact path
  auto box = generate_box(spec, 11);
  ASSERT_TRUE(box);
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(box->embedding[c].torus1, 16u);
    EXPECT_EQ(box->embedding[c].torus2, 16u);
    EXPECT_LE(box->embedding[c].clipped_fraction, 1e-4) << "component " << c;
  }
}

}  // namespace
}  // namespace windlog::wind
