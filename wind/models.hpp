#pragma once
// Turbulence spectrum models of the paper (Section 2.3-2.4, Eqs. 6-11), in the normalised form
// G(f) = n S(n) / u*^2 against the reduced frequency f = n z / U, and in the dimensional form
// S(n) [m^2 s^-2 Hz^-1] = u*^2 G(f) / n (Eq. 10). One-sided: the integral of S over n > 0 is the
// variance. Pure functions and value types.

#include <string_view>

namespace windlog::wind {

// f = n z / U. Requires mean_speed_ms > 0.
double reduced_frequency(double n_hz, double height_m, double mean_speed_ms);

double kolmogorov_normalised(double f);                    // Eq. 6: 0.26 f^(-2/3)
double davenport_normalised(double n_hz, double mean_ms);  // Eq. 7, x = 1200 n / U
double kaimal_u_normalised(double f);                      // Eq. 8: 200 f / (1+50 f)^(5/3)
double kaimal_v_normalised(double f);                      // Eq. 11: 15 f / (1+9.5 f)^(5/3)

// Olesen general form (Eq. 9): G(f) = A f^gamma / (1 + B f^alpha)^beta.
struct OlesenParams {
  double A = 0, B = 0, alpha = 0, beta = 0, gamma = 0;
};
double olesen_normalised(const OlesenParams& p, double f);

// Criterion (I): gamma - alpha beta = -2/3 (Kolmogorov's high-frequency slope).
inline constexpr double kKolmogorovSlope = -2.0 / 3.0;
double beta_from_criterion_one(double alpha, double gamma);  // (gamma + 2/3) / alpha
// How far p is from (I): gamma - alpha beta + 2/3 (zero when it holds).
double criterion_one_residual(const OlesenParams& p);

// The Kaimal-Simiu u spectrum written as an Olesen member (A=200, B=50, alpha=gamma=1, beta=5/3).
OlesenParams kaimal_u_as_olesen();
OlesenParams kaimal_v_as_olesen();

// Peak of G(f) (criteria II and III). In general the maximum sits at B f^alpha =
// gamma / (alpha beta - gamma); where (I) holds that is 1.5 gamma, the paper's form.
// Requires gamma > 0 and alpha beta > gamma.
struct Peak {
  double f = 0;      // f_m, reduced frequency of the maximum
  double value = 0;  // G_m = G(f_m)
};
Peak olesen_peak(const OlesenParams& p);
// Criteria (II)/(III) inverted: the A and B that put the peak of G at (f_m, G_m), given alpha,
// beta and gamma that satisfy (I).
OlesenParams olesen_from_peak(double f_m, double G_m, double alpha, double beta, double gamma);

// The exact variance integral sigma^2 / u*^2 = int_0^inf G(f)/f df
//   = (A/alpha) B^(-gamma/alpha) Beta(gamma/alpha, beta - gamma/alpha),
// valid for gamma > 0 and alpha beta > gamma (NaN otherwise). The paper's (IV), 1.5 A / B, is
// exact only for alpha = gamma = 1, beta = 5/3.
double olesen_variance_ratio_exact(const OlesenParams& p);
double olesen_variance_ratio_paper(const OlesenParams& p);  // 1.5 A / B, for comparison only

// A spectrum model bound to a site: which family, its parameters, height, mean speed and u*.
enum class ModelKind { kKaimalU, kKaimalV, kOlesen, kDavenport, kKolmogorov };
std::string_view model_kind_name(ModelKind kind);  // "kaimal", "kaimal-v", "olesen", ...

struct SpectrumModel {
  ModelKind kind = ModelKind::kKaimalU;
  OlesenParams olesen{};  // used when kind == kOlesen
  double height_m = 3.0;
  double mean_speed_ms = 1.0;
  double ustar_ms = 0.1;

  double normalised(double f) const;  // G(f)
  double psd(double n_hz) const;      // S(n) = u*^2 G(n z / U) / n, m^2 s^-2 Hz^-1; 0 at n <= 0
};

}  // namespace windlog::wind
