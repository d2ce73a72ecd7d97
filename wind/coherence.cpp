#include "wind/coherence.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <string>

#include <vector>

#include "wind/fftw.hpp"

namespace windlog::wind {
namespace {

// IEC 61400-1 ed. 3, Annex B (exponential coherence model): coh = exp(-a sqrt((f d / U)^2 +
// (b d / L_c)^2)) with a = 12, b = 0.12, L_c = 8.1 Lambda_1.
constexpr double kIecDecay = 12.0;
constexpr double kIecScaleTerm = 0.12;
constexpr double kIecScalePerLambda = 8.1;
constexpr double kIecLambdaPerHeight = 0.7;
constexpr double kIecLambdaHeightLimitM = 60.0;
constexpr double kIecLambdaAboveLimitM = 42.0;

}  // namespace

std::string_view coherence_kind_name(CoherenceKind kind) {
  switch (kind) {
    case CoherenceKind::kNone:
      return "none";
    case CoherenceKind::kDavenport:
      return "davenport";
    case CoherenceKind::kIec:
      return "iec";
  }
  return "none";
}

Expected<CoherenceKind, SynthesisError> parse_coherence_kind(std::string_view name) {
  for (auto k : {CoherenceKind::kNone, CoherenceKind::kDavenport, CoherenceKind::kIec})
    if (name == coherence_kind_name(k)) return k;
  return unexpected(SynthesisError{
      SynthesisErrc::kInvalidModel,
      "unknown coherence model '" + std::string(name) + "' (davenport, iec or none)"});
}

std::string_view lateral_domain_name(LateralDomain domain) {
  return domain == LateralDomain::kPeriodic ? "periodic" : "line";
}

Expected<LateralDomain, SynthesisError> parse_lateral_domain(std::string_view name) {
  for (auto d : {LateralDomain::kLine, LateralDomain::kPeriodic})
    if (name == lateral_domain_name(d)) return d;
  return unexpected(
      SynthesisError{SynthesisErrc::kInvalidModel,
                     "unknown lateral domain '" + std::string(name) + "' (line or periodic)"});
}

Expected<void, SynthesisError> check_coherence(const CoherenceModel& model) {
  for (double c : {model.decay_u, model.decay_v}) {
    if (!(c >= 0) || !std::isfinite(c)) {
      return unexpected(
          SynthesisError{SynthesisErrc::kInvalidModel,
                         "coherence decay must be a finite number >= 0, got " + std::to_string(c)});
    }
  }
  return {};
}

Expected<void, SynthesisError> parse_coherence_decay(std::string_view text, CoherenceModel& model) {
  const auto fail = [&] {
    return unexpected(SynthesisError{
        SynthesisErrc::kInvalidModel,
        "coherence decay needs two numbers >= 0 as C_u,C_v, got '" + std::string(text) + "'"});
  };
  const auto comma = text.find(',');
  if (comma == std::string_view::npos) return fail();
  double values[2];
  const std::string_view parts[2] = {text.substr(0, comma), text.substr(comma + 1)};
  for (int i = 0; i < 2; ++i) {
    const std::string part(parts[i]);
    std::size_t used = 0;
    try {
      values[i] = std::stod(part, &used);
    } catch (const std::exception&) {
      return fail();
    }
    if (used != part.size() || part.empty()) return fail();
  }
  CoherenceModel parsed = model;
  parsed.decay_u = values[0];
  parsed.decay_v = values[1];
  WINDLOG_TRY(check_coherence(parsed));
  model = parsed;
  return {};
}

double iec_coherence_scale_m(double height_m) {
  const double lambda1 =
      height_m <= kIecLambdaHeightLimitM ? kIecLambdaPerHeight * height_m : kIecLambdaAboveLimitM;
  return kIecScalePerLambda * lambda1;
}

double coherence(const CoherenceModel& model, int component, double separation_m, double freq_hz,
                 double mean_speed_ms, double height_m) {
  const double d = std::fabs(separation_m);
  if (d == 0.0) return 1.0;
  switch (model.kind) {
    case CoherenceKind::kNone:
      return 0.0;
    case CoherenceKind::kDavenport: {
      const double c = component == 0 ? model.decay_u : model.decay_v;
      return std::exp(-c * std::fabs(freq_hz) * d / mean_speed_ms);
    }
    case CoherenceKind::kIec: {
      const double a = freq_hz * d / mean_speed_ms;
      const double b = kIecScaleTerm * d / iec_coherence_scale_m(height_m);
      return std::exp(-kIecDecay * std::sqrt(a * a + b * b));
    }
  }
  return 0.0;
}

double coherence_decay_per_spacing(const CoherenceModel& model, int component, double spacing_m,
                                   double freq_hz, double mean_speed_ms, double height_m) {
  switch (model.kind) {
    case CoherenceKind::kNone:
      return std::numeric_limits<double>::infinity();
    case CoherenceKind::kDavenport: {
      const double c = component == 0 ? model.decay_u : model.decay_v;
      return c * std::fabs(freq_hz) * spacing_m / mean_speed_ms;
    }
    case CoherenceKind::kIec: {
      const double a = freq_hz * spacing_m / mean_speed_ms;
      const double b = kIecScaleTerm * spacing_m / iec_coherence_scale_m(height_m);
      return kIecDecay * std::sqrt(a * a + b * b);
    }
  }
  return std::numeric_limits<double>::infinity();
}

double neighbour_coherence(const CoherenceModel& model, double spacing_m, double lowest_hz,
                           double mean_speed_ms, double height_m) {
  return coherence(model, 0, spacing_m, lowest_hz, mean_speed_ms, height_m);
}

std::size_t smooth_size_at_least(std::size_t n, bool even) {
  const auto smooth = [](std::size_t m) {
    for (std::size_t f : {2u, 3u, 5u})
      while (m % f == 0) m /= f;
    return m == 1;
  };
  std::size_t p = std::max<std::size_t>(n, 1);
  while (!smooth(p) || (even && p % 2 != 0)) ++p;
  return p;
}

std::size_t embedding_size(std::size_t points, LateralDomain domain) {
  if (domain == LateralDomain::kPeriodic || points <= 1) return std::max<std::size_t>(points, 1);
  return smooth_size_at_least(2 * (points - 1), false);
}

struct CirculantEmbedding::Impl {
  std::vector<double> sin2_half;  // 4 sin^2(pi q / P): 1 - 2 rho cos theta + rho^2 - (1-rho)^2
  std::vector<double> cos_half;   // cos(pi q / P), for odd P
  FftwBuffer<double> row;
  FftwBuffer<std::complex<double>> spectrum;
  FftwPlan<double> plan;
};

CirculantEmbedding::CirculantEmbedding(std::size_t torus_points)
    : torus_(torus_points), impl_(std::make_unique<Impl>()) {
  impl_->sin2_half.resize(torus_);
  impl_->cos_half.resize(torus_);
  for (std::size_t q = 0; q < torus_; ++q) {
    const double h = std::numbers::pi * static_cast<double>(q) / static_cast<double>(torus_);
    impl_->sin2_half[q] = 4.0 * std::sin(h) * std::sin(h);
    impl_->cos_half[q] = std::cos(h);
  }
  impl_->row = FftwBuffer<double>(torus_);
  impl_->spectrum = FftwBuffer<std::complex<double>>(torus_ / 2 + 1);
  impl_->plan =
      FftwPlan<double>::r2c(torus_, impl_->row.data(), impl_->spectrum.data(), FFTW_ESTIMATE);
}

CirculantEmbedding::~CirculantEmbedding() = default;
CirculantEmbedding::CirculantEmbedding(CirculantEmbedding&&) noexcept = default;
CirculantEmbedding& CirculantEmbedding::operator=(CirculantEmbedding&&) noexcept = default;

void CirculantEmbedding::eigenvalues(std::span<const double> row, std::span<double> out,
                                     EmbeddingStats& stats) {
  const std::size_t p = torus_;
  for (std::size_t j = 0; j < p; ++j) impl_->row[j] = row[std::min(j, p - j)];
  impl_->plan.execute();
  double sum = 0.0;
  for (std::size_t q = 0; q <= p / 2; ++q) sum += impl_->spectrum[q].real();
  const double mean = std::max(sum / static_cast<double>(p / 2 + 1), 1e-300);
  ++stats.rows;
  for (std::size_t q = 0; q < p; ++q) {
    double lambda = impl_->spectrum[std::min(q, p - q)].real();
    // Rounding leaves eigenvalues of a valid embedding within ~1e-15 of 0 on either side: only
    // a clearly negative one means the row is not embeddable, and it is counted.
    if (lambda < 0) {
      if (lambda < -1e-12 * mean) {
        ++stats.clipped;
        stats.min_eigenvalue = std::min(stats.min_eigenvalue, lambda / mean);
      }
      lambda = 0.0;
    }
    out[q] = lambda;
  }
}

CirculantEmbedding::ExponentialRow CirculantEmbedding::exponential_row(double a) const {
  ExponentialRow r;  // a = infinity: rho = 0, the identity
  if (!(a < std::numeric_limits<double>::infinity())) return r;
  const std::size_t p = torus_;
  const double rho = std::exp(-a);
  r.one_minus = -std::expm1(-a);
  if (p % 2 == 0) {
    r.first = -std::expm1(-a * static_cast<double>(p / 2));
  } else {
    const double k1 = static_cast<double>((p + 1) / 2);
    // 1 + rho - 2 rho^(K+1) = (1 - rho^(K+1)) + rho (1 - rho^K), free of cancellation.
    r.first = -std::expm1(-a * k1) - rho * std::expm1(-a * (k1 - 1.0));
    r.second = 2.0 * std::exp(-a * k1);
  }
  return r;
}

double CirculantEmbedding::exponential_eigenvalue(const ExponentialRow& row, std::size_t q) const {
  const double om = row.one_minus, rho = 1.0 - om;
  // D = 1 - 2 rho cos theta + rho^2 = (1 - rho)^2 + 4 rho sin^2(theta / 2).
  const double d = om * om + rho * impl_->sin2_half[q];
  if (!(d > 0)) return q == 0 ? static_cast<double>(torus_) : 0.0;  // coh = 1 (a = 0): all in q = 0
  if (torus_ % 2 == 0) return om * (1.0 + rho) * (q % 2 == 0 ? row.first : 2.0 - row.first) / d;
  if (q == 0) return om * row.first / d;
  const double sign = q % 2 == 0 ? 1.0 : -1.0;
  return om * (1.0 + rho - sign * row.second * impl_->cos_half[q]) / d;
}

void CirculantEmbedding::exponential_eigenvalues(double a, std::span<double> out,
                                                 EmbeddingStats& stats) const {
  ++stats.rows;
  const ExponentialRow row = exponential_row(a);
  for (std::size_t q = 0; q < out.size(); ++q) out[q] = exponential_eigenvalue(row, q);
}

}  // namespace windlog::wind
