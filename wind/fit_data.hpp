#pragma once
// The data side of the Olesen fit: the log-binned, normalised spectrum in the form the residuals
// use, with the statistical corrections for log-averaging a periodogram, and the observed peak
// (criteria II/III's "observed position and value of the maximum").

#include <vector>

#include "wind/psd.hpp"

namespace windlog::wind {

// log10 of an average of m independent exponential variables (periodogram ordinates of a
// Gaussian process) has mean log10(S) + log_bias_dex(m) and standard deviation log_sd_dex(m):
// bias = (digamma(m) - ln m) / ln 10 (about -0.25 dex for m = 1), sd = sqrt(trigamma(m)) / ln 10.
// Exact for integer m >= 1; m < 1 is treated as 1.
double log_bias_dex(int m);
double log_sd_dex(int m);

// One fit point per bin with positive power.
struct FitData {
  std::vector<double> log_f;    // ln f, f = n z / U
  std::vector<double> log10_G;  // log10(n S / u*^2) - log_bias_dex(count): bias-corrected
  std::vector<double> sd_dex;   // log_sd_dex(count)
  std::vector<int> count;       // periodogram ordinates in the bin
};
// Bins with psd <= 0 (or non-finite) are dropped: they have no logarithm. Without
// correct_log_bias the bias term is 0 (for deterministic spectra); sd_dex is kept as the weight.
FitData make_fit_data(const NormalisedSpectrum& s, const BinnedSpectrum& b,
                      bool correct_log_bias = true);

// The observed maximum of the bias-corrected log spectrum: the argmax of the 1-2-1 smoothed
// log10 G locates the peak bin i; a quadratic in ln f, least-squares weighted by 1/sd^2 through
// the raw corrected values of bins i-2 .. i+2 (clipped to the data), refines it. When that
// quadratic is not concave, or its vertex leaves the span of those bins, the smoothed maximum is
// returned instead. Requires at least one point.
struct ObservedPeak {
  double log_f = 0;    // ln f_m
  double log10_G = 0;  // log10 G_m
};
ObservedPeak observed_peak(const FitData& d);

}  // namespace windlog::wind
