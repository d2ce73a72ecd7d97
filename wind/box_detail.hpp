#pragma once
// Internal steps of generate_box() (wind/box_generate.cpp), apart so each is testable alone.

#include "wind/box.hpp"

namespace windlog::wind::detail {

// Imposes low.series on the u spectra held in `box`'s rows (bins 1 .. nt/2, before the time
// transform). With L_k the series' Fourier coefficients (in the c2r convention), w_H the cosine
// half-octave high weight at the cut-off and coh(r_p) the u coherence between point p and the
// constrained point h, every point gets
//   X_p += coh(r_p) (L_k - (1 - w_H) X_h),
// so X_h = w_H X_h + L_k: the constrained point carries the measured low band in place of the
// model's (power-complementary across the crossover), and every other point the conditional
// (kriged) share of that change that its coherence with h implies. Bins where w_H = 1 are left.
void impose_low_band(const BoxSpec& spec, const BoxLowBand& low, Box& box);

}  // namespace windlog::wind::detail
