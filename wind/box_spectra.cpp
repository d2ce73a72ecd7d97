#include "wind/box_spectra.hpp"

#include <cmath>

#include "wind/synthesis.hpp"

namespace windlog::wind {
namespace {

constexpr double kLambdaPerHeight = 0.7, kLambdaHeightLimitM = 60.0, kLambdaAboveM = 42.0;
constexpr double kLengthPerLambda[3] = {8.1, 2.7, 0.66};
constexpr double kSigmaRatio[3] = {1.0, 0.8, 0.5};

}  // namespace

std::optional<IecClass> parse_iec_class(std::string_view name) {
  if (name == "A") return IecClass::kA;
  if (name == "B") return IecClass::kB;
  if (name == "C") return IecClass::kC;
  return std::nullopt;
}

double iec_reference_intensity(IecClass c) {
  switch (c) {
    case IecClass::kA:
      return 0.16;
    case IecClass::kB:
      return 0.14;
    case IecClass::kC:
      return 0.12;
  }
  return 0.16;
}

IecKaimal iec_kaimal(IecClass c, double hub_speed_ms, double hub_height_m) {
  IecKaimal m;
  m.hub_speed_ms = hub_speed_ms;
  m.lambda1_m =
      hub_height_m < kLambdaHeightLimitM ? kLambdaPerHeight * hub_height_m : kLambdaAboveM;
  const double sigma_u = iec_reference_intensity(c) * (0.75 * hub_speed_ms + 5.6);
  for (int k = 0; k < 3; ++k) {
    m.sigma_ms[k] = kSigmaRatio[k] * sigma_u;
    m.length_m[k] = kLengthPerLambda[k] * m.lambda1_m;
  }
  return m;
}

double iec_kaimal_psd(double sigma_ms, double length_m, double speed_ms, double n_hz) {
  if (n_hz <= 0.0) return 0.0;
  const double t = length_m / speed_ms;
  return 4.0 * sigma_ms * sigma_ms * t / std::pow(1.0 + 6.0 * n_hz * t, 5.0 / 3.0);
}

void set_iec_kaimal_spectra(const IecKaimal& model, BoxSpec& spec) {
  for (int k = 0; k < 3; ++k) {
    const double sigma = model.sigma_ms[k], length = model.length_m[k], u = model.hub_speed_ms;
    spec.psd[k] = [=](double n) { return iec_kaimal_psd(sigma, length, u, n); };
  }
}

double kaimal_w_normalised(double f) {
  return 2.0 * f / (1.0 + 5.3 * std::pow(f, 5.0 / 3.0));
}

std::optional<SessionSpectra> session_spectra(const SessionTurbulence& t) {
  if (!(t.height_m > 0 && t.mean_speed_ms > 0 && t.sigma_ms > 0 && t.sensor_dt_s > 0 &&
        t.window_samples >= 4))
    return std::nullopt;
  SpectrumModel u;
  u.kind = ModelKind::kOlesen;
  u.olesen = t.olesen;
  u.height_m = t.height_m;
  u.mean_speed_ms = t.mean_speed_ms;
  u.ustar_ms = 0.1;
  const SigmaBand band{1.0 / (t.window_samples * t.sensor_dt_s), 0.5 / t.sensor_dt_s};
  auto scaled = scale_model_to_sigma(u, t.sigma_ms, band, 0, t.sensor_dt_s);
  if (!scaled || !(scaled->ustar_ms > 0) || !std::isfinite(scaled->ustar_ms)) return std::nullopt;
  SessionSpectra s;
  s.u = *scaled;
  s.v = *scaled;
  s.v.kind = ModelKind::kKaimalV;
  s.w_kaimal = *scaled;
  return s;
}

void set_session_spectra(const SessionSpectra& s, BoxSpec& spec) {
  const SpectrumModel u = s.u, v = s.v, w = s.w_kaimal;
  spec.psd[0] = [u](double n) { return u.psd(n); };
  spec.psd[1] = [v](double n) { return v.psd(n); };
  spec.psd[2] = [w](double n) {
    if (n <= 0.0) return 0.0;
    const double f = reduced_frequency(n, w.height_m, w.mean_speed_ms);
    return w.ustar_ms * w.ustar_ms * kaimal_w_normalised(f) / n;
  };
}

}  // namespace windlog::wind
