#include "wind/fftw.hpp"

#include <mutex>

namespace windlog::wind {
namespace {

// FFTW's planner (shared by fftw3 and fftw3f) is not thread-safe: every plan creation and
// destruction in the process goes through FftwPlan, under this mutex.
std::mutex& planner_mutex() {
  static std::mutex m;
  return m;
}

// The planner calls of each precision, reachable only from here (so only under the mutex).
template <class Real>
struct Planner;

template <>
struct Planner<double> {
  static fftw_plan r2c(int n, double* in, fftw_complex* out, unsigned flags) {
    return fftw_plan_dft_r2c_1d(n, in, out, flags);
  }
  static fftw_plan c2r(int n, fftw_complex* in, double* out, unsigned flags) {
    return fftw_plan_dft_c2r_1d(n, in, out, flags);
  }
  static fftw_plan c2c_batch(int n, int howmany, fftw_complex* in, fftw_complex* out, int sign,
                             unsigned flags) {
    return fftw_plan_many_dft(1, &n, howmany, in, nullptr, 1, n, out, nullptr, 1, n, sign, flags);
  }
  static fftw_plan hc2r_columns(int n, int howmany, double* in, double* out, unsigned flags) {
    const fftw_r2r_kind kind = FFTW_HC2R;
    return fftw_plan_many_r2r(1, &n, howmany, in, nullptr, howmany, 1, out, nullptr, howmany, 1,
                              &kind, flags);
  }
  static fftw_plan c2c_strided(int n, int stride, int howmany, int dist, fftw_complex* in,
                               fftw_complex* out, int sign, unsigned flags) {
    return fftw_plan_many_dft(1, &n, howmany, in, nullptr, stride, dist, out, nullptr, stride, dist,
                              sign, flags);
  }
  static fftw_plan redft00(int rank, const int* n, double* in, double* out, unsigned flags) {
    const fftw_r2r_kind kinds[2] = {FFTW_REDFT00, FFTW_REDFT00};
    return fftw_plan_r2r(rank, n, in, out, kinds, flags);
  }
  static void destroy(fftw_plan p) { fftw_destroy_plan(p); }
};

template <>
struct Planner<float> {
  static fftwf_plan r2c(int n, float* in, fftwf_complex* out, unsigned flags) {
    return fftwf_plan_dft_r2c_1d(n, in, out, flags);
  }
  static fftwf_plan c2r(int n, fftwf_complex* in, float* out, unsigned flags) {
    return fftwf_plan_dft_c2r_1d(n, in, out, flags);
  }
  static fftwf_plan c2c_batch(int n, int howmany, fftwf_complex* in, fftwf_complex* out, int sign,
                              unsigned flags) {
    return fftwf_plan_many_dft(1, &n, howmany, in, nullptr, 1, n, out, nullptr, 1, n, sign, flags);
  }
  static fftwf_plan hc2r_columns(int n, int howmany, float* in, float* out, unsigned flags) {
    const fftwf_r2r_kind kind = FFTW_HC2R;
    return fftwf_plan_many_r2r(1, &n, howmany, in, nullptr, howmany, 1, out, nullptr, howmany, 1,
                               &kind, flags);
  }
  static fftwf_plan c2c_strided(int n, int stride, int howmany, int dist, fftwf_complex* in,
                                fftwf_complex* out, int sign, unsigned flags) {
    return fftwf_plan_many_dft(1, &n, howmany, in, nullptr, stride, dist, out, nullptr, stride,
                               dist, sign, flags);
  }
  static fftwf_plan redft00(int rank, const int* n, float* in, float* out, unsigned flags) {
    const fftwf_r2r_kind kinds[2] = {FFTW_REDFT00, FFTW_REDFT00};
    return fftwf_plan_r2r(rank, n, in, out, kinds, flags);
  }
  static void destroy(fftwf_plan p) { fftwf_destroy_plan(p); }
};

}  // namespace

template <class Real>
FftwPlan<Real> FftwPlan<Real>::r2c(std::size_t n, Real* in, Complex* out, unsigned flags) {
  const std::lock_guard lock(planner_mutex());
  return FftwPlan(Planner<Real>::r2c(static_cast<int>(n), in, as_fftw(out), flags));
}

template <class Real>
FftwPlan<Real> FftwPlan<Real>::c2r(std::size_t n, Complex* in, Real* out, unsigned flags) {
  const std::lock_guard lock(planner_mutex());
  return FftwPlan(Planner<Real>::c2r(static_cast<int>(n), as_fftw(in), out, flags));
}

template <class Real>
FftwPlan<Real> FftwPlan<Real>::c2c_batch(std::size_t n, std::size_t howmany, Complex* in,
                                         Complex* out, int sign, unsigned flags) {
  const std::lock_guard lock(planner_mutex());
  return FftwPlan(Planner<Real>::c2c_batch(static_cast<int>(n), static_cast<int>(howmany),
                                           as_fftw(in), as_fftw(out), sign, flags));
}

template <class Real>
FftwPlan<Real> FftwPlan<Real>::hc2r_columns(std::size_t n, std::size_t howmany, Real* in, Real* out,
                                            unsigned flags) {
  const std::lock_guard lock(planner_mutex());
  return FftwPlan(
      Planner<Real>::hc2r_columns(static_cast<int>(n), static_cast<int>(howmany), in, out, flags));
}

template <class Real>
FftwPlan<Real> FftwPlan<Real>::c2c_strided(std::size_t n, std::size_t stride, std::size_t howmany,
                                           std::size_t dist, Complex* in, Complex* out, int sign,
                                           unsigned flags) {
  const std::lock_guard lock(planner_mutex());
  return FftwPlan(Planner<Real>::c2c_strided(static_cast<int>(n), static_cast<int>(stride),
                                             static_cast<int>(howmany), static_cast<int>(dist),
                                             as_fftw(in), as_fftw(out), sign, flags));
}

template <class Real>
FftwPlan<Real> FftwPlan<Real>::redft00_2d(std::size_t n1, std::size_t n2, Real* in, Real* out,
                                          unsigned flags) {
  const std::lock_guard lock(planner_mutex());
  // FFTW's row-major dims: n2 rows of n1 (axis 1 fastest); a size-1 axis drops out of the rank.
  int dims[2] = {static_cast<int>(n2), static_cast<int>(n1)};
  if (n2 == 1) return FftwPlan(Planner<Real>::redft00(1, dims + 1, in, out, flags));
  if (n1 == 1) return FftwPlan(Planner<Real>::redft00(1, dims, in, out, flags));
  return FftwPlan(Planner<Real>::redft00(2, dims, in, out, flags));
}

template <class Real>
void FftwPlan<Real>::reset() {
  if (plan_ == nullptr) return;
  const std::lock_guard lock(planner_mutex());
  Planner<Real>::destroy(std::exchange(plan_, nullptr));
}

template class FftwPlan<double>;
template class FftwPlan<float>;

}  // namespace windlog::wind
