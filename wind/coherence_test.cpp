#include "wind/coherence.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <vector>

namespace windlog::wind {
namespace {

TEST(Coherence, NamesRoundTripAndUnknownOnesAreRefused) {
  for (auto k : {CoherenceKind::kNone, CoherenceKind::kDavenport, CoherenceKind::kIec})
    EXPECT_EQ(*parse_coherence_kind(coherence_kind_name(k)), k);
  const auto bad = parse_coherence_kind("vonkarman");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("vonkarman"), std::string::npos);
  EXPECT_NE(bad.error().message.find("davenport"), std::string::npos);
  for (auto d : {LateralDomain::kLine, LateralDomain::kPeriodic})
    EXPECT_EQ(*parse_lateral_domain(lateral_domain_name(d)), d);
  EXPECT_FALSE(parse_lateral_domain("torus"));
}

TEST(Coherence, DecayParsesTwoFiniteNonNegativeNumbers) {
  CoherenceModel m;
  ASSERT_TRUE(parse_coherence_decay("12,8.5", m));
  EXPECT_EQ(m.decay_u, 12.0);
  EXPECT_EQ(m.decay_v, 8.5);
  // Table of refusals; the model is left as it was.
  for (const char* text :
       {"", "12", "12,", ",3", "a,b", "1,2,3", "-1,2", "2,-0.5", "nan,1", "1,inf", "1 ,2x"}) {
    CoherenceModel before = m;
    EXPECT_FALSE(parse_coherence_decay(text, m)) << text;
    EXPECT_EQ(m.decay_u, before.decay_u) << text;
    EXPECT_EQ(m.decay_v, before.decay_v) << text;
  }
  m.decay_u = -0.1;
  EXPECT_FALSE(check_coherence(m));
  m.decay_u = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(check_coherence(m));
}

TEST(Coherence, ModelsAreTheirFormulas) {
  CoherenceModel dav{CoherenceKind::kDavenport, 10.0, 6.5};
  const double n = 0.1, d = 0.5, U = 3.0, z = 3.0;
  EXPECT_DOUBLE_EQ(coherence(dav, 0, d, n, U, z), std::exp(-10.0 * n * d / U));
  EXPECT_DOUBLE_EQ(coherence(dav, 1, d, n, U, z), std::exp(-6.5 * n * d / U));
  // The example: 0.8-0.9 at 0.1 Hz, 0.5 m, 3 m/s for C of 7-16... within that band
  // for the default C_u.
  EXPECT_GT(coherence(dav, 0, d, n, U, z), 0.8);
  EXPECT_LT(coherence(dav, 0, d, n, U, z), 0.9);
  CoherenceModel iec{CoherenceKind::kIec, 0, 0};
  EXPECT_DOUBLE_EQ(iec_coherence_scale_m(3.0), 8.1 * 0.7 * 3.0);
  EXPECT_DOUBLE_EQ(iec_coherence_scale_m(90.0), 8.1 * 42.0);
  const double lc = iec_coherence_scale_m(z);
  EXPECT_DOUBLE_EQ(
      coherence(iec, 0, d, n, U, z),
      std::exp(-12.0 * std::sqrt(std::pow(n * d / U, 2) + std::pow(0.12 * d / lc, 2))));
  CoherenceModel none{};
  EXPECT_EQ(coherence(none, 0, d, n, U, z), 0.0);
  // Both are exponential in d: coh(j spacing) = exp(-a j), the row the embedding's closed
  // form assumes.
  for (const auto& m : {dav, iec}) {
    for (int c = 0; c < 2; ++c) {
      const double a = coherence_decay_per_spacing(m, c, d, n, U, z);
      for (int j = 0; j < 20; ++j)
        EXPECT_NEAR(coherence(m, c, j * d, n, U, z), std::exp(-a * j), 1e-14) << j;
    }
  }
  EXPECT_EQ(coherence_decay_per_spacing(none, 0, d, n, U, z),
            std::numeric_limits<double>::infinity());
  for (const auto& m : {dav, iec, none}) {
    EXPECT_EQ(coherence(m, 0, 0.0, n, U, z), 1.0);
    EXPECT_EQ(coherence(m, 0, -d, n, U, z), coherence(m, 0, d, n, U, z));  // symmetric
  }
}

TEST(Coherence, EmbeddingSizeIsSmoothAndLargeEnough) {
  for (std::size_t m : {1u, 2u, 3u, 5u, 16u, 33u, 64u, 100u, 257u}) {
    const std::size_t p = embedding_size(m, LateralDomain::kLine);
    EXPECT_GE(p, m <= 1 ? 1 : 2 * (m - 1)) << m;
    std::size_t r = p;
    for (std::size_t f : {2u, 3u, 5u})
      while (r % f == 0) r /= f;
    EXPECT_EQ(r, 1u) << m;
    EXPECT_EQ(embedding_size(m, LateralDomain::kPeriodic), m);
  }
  EXPECT_EQ(embedding_size(64, LateralDomain::kLine), 128u);
}

// lambda = DFT of the circular row; its inverse DFT gives the row back, so the embedded
// covariance on the first M points is exactly the Toeplitz coherence matrix.
TEST(CirculantEmbedding, EigenvaluesAreTheRowsSpectrumAndNonNegativeForTheModels) {
  const CoherenceModel models[] = {{CoherenceKind::kDavenport, 10.0, 6.5},
                                   {CoherenceKind::kDavenport, 16.0, 16.0},
                                   {CoherenceKind::kIec, 0, 0}};
  for (std::size_t m : {2u, 3u, 16u, 64u}) {
    for (LateralDomain domain : {LateralDomain::kLine, LateralDomain::kPeriodic}) {
      const std::size_t p = embedding_size(m, domain);
      CirculantEmbedding e(p);
      std::vector<double> row(p / 2 + 1), lambda(p);
      EmbeddingStats stats;
      for (const auto& model : models) {
        for (double n : {0.0, 0.001, 0.05, 0.3, 2.0, 30.0}) {
          for (double spacing : {0.05, 0.5, 3.0}) {
            for (std::size_t j = 0; j < row.size(); ++j)
              row[j] = coherence(model, 0, static_cast<double>(j) * spacing, n, 3.0, 3.0);
            e.eigenvalues(row, lambda, stats);
            for (std::size_t j = 0; j < p; ++j) {
              std::complex<double> back = 0;
              for (std::size_t q = 0; q < p; ++q)
                back +=
                    lambda[q] * std::polar(1.0, 2 * std::numbers::pi * static_cast<double>(q * j) /
                                                    static_cast<double>(p));
              EXPECT_NEAR(back.real() / static_cast<double>(p), row[std::min(j, p - j)], 1e-12)
                  << "M " << m << " n " << n << " spacing " << spacing;
            }
          }
        }
      }
      EXPECT_EQ(stats.clipped, 0u) << "M " << m;
      EXPECT_EQ(stats.rows, 3u * 6u * 3u);
    }
  }
}

// The closed form for exponential rows is the FFT of the row, for even and odd tori, from
// independent points (a = infinity) to full coherence (a = 0), where it stays accurate as
// rho -> 1 (no 0/0, lambda_0 -> P).
TEST(CirculantEmbedding, TheClosedFormOfExponentialRowsIsTheirSpectrum) {
  for (std::size_t p : {1u, 2u, 3u, 5u, 16u, 27u, 128u, 243u}) {
    CirculantEmbedding e(p);
    std::vector<double> row(p / 2 + 1), fft(p), closed(p);
    EmbeddingStats stats;
    for (double a :
         {0.0, 1e-9, 1e-4, 0.01, 0.3, 2.0, 50.0, std::numeric_limits<double>::infinity()}) {
      for (std::size_t j = 0; j < row.size(); ++j)
        row[j] = j == 0 ? 1.0 : std::exp(-a * static_cast<double>(j));
      e.eigenvalues(row, fft, stats);
      e.exponential_eigenvalues(a, closed, stats);
      double sum = 0;
      for (std::size_t q = 0; q < p; ++q) {
        EXPECT_NEAR(closed[q], fft[q], 1e-9 * static_cast<double>(p))
            << "P " << p << " a " << a << " q " << q;
        EXPECT_GE(closed[q], 0.0);
        sum += closed[q];
      }
      EXPECT_NEAR(sum / static_cast<double>(p), 1.0, 1e-9) << "P " << p << " a " << a;  // r_0
    }
  }
}

// A row that is not convex (a Gaussian bump, coh = exp(-(d/l)^2) with l several spacings) has
// a minimal embedding with negative eigenvalues: they are set to 0 and counted, not hidden.
TEST(CirculantEmbedding, NegativeEigenvaluesOfANonConvexRowAreClippedAndCounted) {
  const std::size_t p = embedding_size(16, LateralDomain::kLine);
  CirculantEmbedding e(p);
  std::vector<double> row(p / 2 + 1), lambda(p);
  for (std::size_t j = 0; j < row.size(); ++j) row[j] = std::exp(-std::pow(j / 6.0, 2));
  EmbeddingStats stats;
  e.eigenvalues(row, lambda, stats);
  EXPECT_GT(stats.clipped, 0u);
  EXPECT_LT(stats.min_eigenvalue, 0.0);
  for (double l : lambda) EXPECT_GE(l, 0.0);
}

}  // namespace
}  // namespace windlog::wind
