#pragma once
// The spectra a turbulence box is made from (docs/boxes.md): the IEC 61400-1 ed. 3 Kaimal model
// of the normal turbulence model (NTM), and a measured session's fitted model. Pure functions.

#include <optional>
#include <string_view>

#include "wind/box.hpp"
#include "wind/models.hpp"

namespace windlog::wind {

// IEC turbulence categories A, B, C: I_ref, the expected turbulence intensity at 15 m/s.
enum class IecClass { kA, kB, kC };
std::optional<IecClass> parse_iec_class(std::string_view name);  // "A", "B", "C"
double iec_reference_intensity(IecClass c);                      // 0.16, 0.14, 0.12

// IEC 61400-1 ed. 3: Lambda_1 = 0.7 z_hub below 60 m, else 42 m; L_u = 8.1, L_v = 2.7 and
// L_w = 0.66 Lambda_1; NTM sigma_u = I_ref (0.75 U_hub + 5.6); sigma_v = 0.8 and
// sigma_w = 0.5 sigma_u. The same spectra at every point (as TurbSim's IECKAI does).
struct IecKaimal {
  double sigma_ms[3] = {0, 0, 0};
  double length_m[3] = {0, 0, 0};
  double lambda1_m = 0;
  double hub_speed_ms = 0;
};
IecKaimal iec_kaimal(IecClass c, double hub_speed_ms, double hub_height_m);
// S(n) = 4 sigma^2 (L/U) / (1 + 6 n L / U)^(5/3), one-sided, m^2 s^-2 Hz^-1.
double iec_kaimal_psd(double sigma_ms, double length_m, double speed_ms, double n_hz);
void set_iec_kaimal_spectra(const IecKaimal& model, BoxSpec& spec);

// Kaimal et al. (1972) vertical spectrum n S_w / u*^2 = 2 f / (1 + 5.3 f^(5/3)), f = n z / U.
double kaimal_w_normalised(double f);

// A session's fit as a box model: u is the fitted Olesen spectrum (Eq. 10) at the sensor's
// height and mean speed, with u* set so that its variance over the sensor's band
// [1 / (window dt), 1 / (2 dt)] is the window's sigma_u; v is Eq. 11 and w the Kaimal w above,
// both with that u*. The spectra are the sensor's: the box does not rescale them with height.
struct SessionTurbulence {
  OlesenParams olesen{};
  double height_m = 0, mean_speed_ms = 0, sigma_ms = 0;
  double sensor_dt_s = 1.0;
  double window_samples = 1024;
};
// The three spectrum models with the rescaled u*; nullopt if sigma or the model is unusable.
struct SessionSpectra {
  SpectrumModel u, v, w_kaimal;  // w_kaimal: height, speed and u* only (its shape is fixed)
};
std::optional<SessionSpectra> session_spectra(const SessionTurbulence& t);
void set_session_spectra(const SessionSpectra& s, BoxSpec& spec);

}  // namespace windlog::wind
