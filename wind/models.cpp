#include "wind/models.hpp"

#include <cmath>
#include <limits>

namespace windlog::wind {

double reduced_frequency(double n_hz, double height_m, double mean_speed_ms) {
  return n_hz * height_m / mean_speed_ms;
}

double kolmogorov_normalised(double f) {
  return 0.26 * std::pow(f, -2.0 / 3.0);
}

double davenport_normalised(double n_hz, double mean_ms) {
  const double x = 1200.0 * n_hz / mean_ms;
  return 4.0 * x * x / std::pow(1.0 + x * x, 4.0 / 3.0);
}

double kaimal_u_normalised(double f) {
  return 200.0 * f / std::pow(1.0 + 50.0 * f, 5.0 / 3.0);
}

double kaimal_v_normalised(double f) {
  return 15.0 * f / std::pow(1.0 + 9.5 * f, 5.0 / 3.0);
}

double olesen_normalised(const OlesenParams& p, double f) {
  return p.A * std::pow(f, p.gamma) / std::pow(1.0 + p.B * std::pow(f, p.alpha), p.beta);
}

double beta_from_criterion_one(double alpha, double gamma) {
  return (gamma - kKolmogorovSlope) / alpha;
}

double criterion_one_residual(const OlesenParams& p) {
  return p.gamma - p.alpha * p.beta - kKolmogorovSlope;
}

OlesenParams kaimal_u_as_olesen() {
  return {200.0, 50.0, 1.0, 5.0 / 3.0, 1.0};
}
OlesenParams kaimal_v_as_olesen() {
  return {15.0, 9.5, 1.0, 5.0 / 3.0, 1.0};
}

Peak olesen_peak(const OlesenParams& p) {
  const double t = p.gamma / (p.alpha * p.beta - p.gamma);  // B f_m^alpha at the maximum
  Peak peak;
  peak.f = std::pow(t / p.B, 1.0 / p.alpha);
  peak.value = olesen_normalised(p, peak.f);
  return peak;
}

OlesenParams olesen_from_peak(double f_m, double G_m, double alpha, double beta, double gamma) {
  OlesenParams p{0, 0, alpha, beta, gamma};
  const double t = gamma / (alpha * beta - gamma);
  p.B = t / std::pow(f_m, alpha);
  p.A = G_m * std::pow(1.0 + t, beta) / std::pow(f_m, gamma);
  return p;
}

double olesen_variance_ratio_exact(const OlesenParams& p) {
  const double a = p.gamma / p.alpha;
  const double b = p.beta - a;
  if (!(p.gamma > 0) || !(b > 0) || !(p.alpha > 0) || !(p.B > 0))
    return std::numeric_limits<double>::quiet_NaN();
  return p.A / p.alpha * std::pow(p.B, -a) * std::beta(a, b);
}

double olesen_variance_ratio_paper(const OlesenParams& p) {
  return 1.5 * p.A / p.B;
}

std::string_view model_kind_name(ModelKind kind) {
  switch (kind) {
    case ModelKind::kKaimalU:
      return "kaimal";
    case ModelKind::kKaimalV:
      return "kaimal-v";
    case ModelKind::kOlesen:
      return "olesen";
    case ModelKind::kDavenport:
      return "davenport";
    case ModelKind::kKolmogorov:
      return "kolmogorov";
  }
  return "unknown";
}

double SpectrumModel::normalised(double f) const {
  switch (kind) {
    case ModelKind::kKaimalU:
      return kaimal_u_normalised(f);
    case ModelKind::kKaimalV:
      return kaimal_v_normalised(f);
    case ModelKind::kOlesen:
      return olesen_normalised(olesen, f);
    case ModelKind::kDavenport:
      // Davenport is written in n and U, not f: recover n from f.
      return davenport_normalised(f * mean_speed_ms / height_m, mean_speed_ms);
    case ModelKind::kKolmogorov:
      return kolmogorov_normalised(f);
  }
  return 0.0;
}

double SpectrumModel::psd(double n_hz) const {
  if (!(n_hz > 0)) return 0.0;
  return ustar_ms * ustar_ms * normalised(reduced_frequency(n_hz, height_m, mean_speed_ms)) / n_hz;
}

}  // namespace windlog::wind
