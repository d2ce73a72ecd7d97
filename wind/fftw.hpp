#pragma once
// The one way wind/ uses FFTW: FftwPlan<Real>, a move-only 1-D real transform plan, and
// FftwBuffer<T>, an FFTW-aligned array. Real is double (fftw3) or float (fftw3f).
//
// Thread safety: FFTW's planner is not thread-safe, so every plan is created and destroyed
// under one process-wide mutex (private to wind/fftw.cpp); that holds for both precisions, as
// they share FFTW's planner state. execute*() does not lock: any number of threads may execute
// plans at once, the same plan included, as long as each call works on its own buffers. A plan
// object itself is thread-compatible (do not move or destroy it while another thread uses it).
//
// Reproducibility: a plan is exactly what the raw FFTW call with the same size, flags and
// buffers would make; FftwBuffer allocates with fftw_malloc / fftwf_malloc, so its alignment is
// FFTW's own (fftw_alloc_real and fftw_alloc_complex allocate the same way).

#include <fftw3.h>

#include <complex>
#include <cstddef>
#include <type_traits>
#include <utility>

namespace windlog::wind {

namespace detail {

template <class Real>
struct FftwApi;

template <>
struct FftwApi<double> {
  using Plan = fftw_plan;
  using Complex = fftw_complex;
  static void* allocate(std::size_t bytes) { return fftw_malloc(bytes); }
  static void release(void* p) { fftw_free(p); }
  static void execute(Plan p) { fftw_execute(p); }
  static void execute_r2c(Plan p, double* in, Complex* out) { fftw_execute_dft_r2c(p, in, out); }
  static void execute_c2r(Plan p, Complex* in, double* out) { fftw_execute_dft_c2r(p, in, out); }
  static void execute_r2r(Plan p, double* in, double* out) { fftw_execute_r2r(p, in, out); }
  static void execute_c2c(Plan p, Complex* in, Complex* out) { fftw_execute_dft(p, in, out); }
  static int alignment_of(double* p) { return fftw_alignment_of(p); }
};

template <>
struct FftwApi<float> {
  using Plan = fftwf_plan;
  using Complex = fftwf_complex;
  static void* allocate(std::size_t bytes) { return fftwf_malloc(bytes); }
  static void release(void* p) { fftwf_free(p); }
  static void execute(Plan p) { fftwf_execute(p); }
  static void execute_r2c(Plan p, float* in, Complex* out) { fftwf_execute_dft_r2c(p, in, out); }
  static void execute_c2r(Plan p, Complex* in, float* out) { fftwf_execute_dft_c2r(p, in, out); }
  static void execute_r2r(Plan p, float* in, float* out) { fftwf_execute_r2r(p, in, out); }
  static void execute_c2c(Plan p, Complex* in, Complex* out) { fftwf_execute_dft(p, in, out); }
  static int alignment_of(float* p) { return fftwf_alignment_of(p); }
};

// The precision an element type belongs to: double for double and std::complex<double>, ...
template <class T>
struct FftwReal {
  using type = T;
};
template <class R>
struct FftwReal<std::complex<R>> {
  using type = R;
};

}  // namespace detail

// An FFTW-aligned array of n elements of T (double, float, std::complex<double> or
// std::complex<float>; std::complex has FFTW's complex layout). Uninitialised, move-only. A
// failed allocation leaves data() == nullptr (check it when n may be huge).
template <class T>
class FftwBuffer {
  using Real = typename detail::FftwReal<T>::type;
  using Api = detail::FftwApi<Real>;
  static_assert(std::is_same_v<Real, double> || std::is_same_v<Real, float>);

 public:
  FftwBuffer() = default;
  explicit FftwBuffer(std::size_t n)
      : data_(static_cast<T*>(Api::allocate(sizeof(T) * n))), size_(data_ ? n : 0) {}
  ~FftwBuffer() { Api::release(data_); }
  FftwBuffer(FftwBuffer&& o) noexcept
      : data_(std::exchange(o.data_, nullptr)), size_(std::exchange(o.size_, 0)) {}
  FftwBuffer& operator=(FftwBuffer&& o) noexcept {
    std::swap(data_, o.data_);
    std::swap(size_, o.size_);
    return *this;
  }
  FftwBuffer(const FftwBuffer&) = delete;
  FftwBuffer& operator=(const FftwBuffer&) = delete;

  T* data() { return data_; }
  const T* data() const { return data_; }
  std::size_t size() const { return size_; }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }

 private:
  T* data_ = nullptr;
  std::size_t size_ = 0;
};

// A plan for one 1-D real transform of n points: r2c (n reals to n/2 + 1 complex bins) or c2r
// (the reverse, unnormalised, destroying its input as FFTW's c2r does); or for a batch of 1-D
// transforms across a 2-D array (c2c_batch, hc2r_columns) for the coherent field. Made on the
// buffers given; execute() runs it on those, execute_r2c/execute_c2r on others of the same size and
// the same fftw_alignment_of() (FFTW's new-array execute rule). Move-only; an empty plan
// (default-constructed, moved from, or a planning failure) converts to false and must not be
// executed.
template <class Real>
class FftwPlan {
  using Api = detail::FftwApi<Real>;

 public:
  using Complex = std::complex<Real>;

  static FftwPlan r2c(std::size_t n, Real* in, Complex* out, unsigned flags);
  static FftwPlan c2r(std::size_t n, Complex* in, Real* out, unsigned flags);
  // `howmany` contiguous complex transforms of n points (transform t at in + t n), sign
  // FFTW_BACKWARD (e^{+2 pi i jk/n}) or FFTW_FORWARD, unnormalised; in == out is allowed.
  static FftwPlan c2c_batch(std::size_t n, std::size_t howmany, Complex* in, Complex* out, int sign,
                            unsigned flags);
  // `howmany` halfcomplex-to-real transforms of n points down the columns of a row-major
  // n x howmany array (element j of column t at in[j * howmany + t]), in place or not: FFTW's
  // HC2R, x_p = sum_q X_q e^{2 pi i qp/n} from r_0 .. r_{n/2}, i_{(n+1)/2 - 1} .. i_1.
  static FftwPlan hc2r_columns(std::size_t n, std::size_t howmany, Real* in, Real* out,
                               unsigned flags);

  // `howmany` complex transforms of n points, element j of transform t at in[t dist + j stride]
  // (the same layout out), sign as c2c_batch; execute_c2c() runs it on other arrays.
  static FftwPlan c2c_strided(std::size_t n, std::size_t stride, std::size_t howmany,
                              std::size_t dist, Complex* in, Complex* out, int sign,
                              unsigned flags);
  // The 2-D DCT-I (FFTW_REDFT00 on both axes, unnormalised) of an n2 x n1 row-major array, axis 1
  // fastest; an axis of 1 point is left as it is (n1, n2 >= 1, not both 1; an axis > 1 needs 2+).
  static FftwPlan redft00_2d(std::size_t n1, std::size_t n2, Real* in, Real* out, unsigned flags);

  FftwPlan() = default;
  ~FftwPlan() { reset(); }
  FftwPlan(FftwPlan&& o) noexcept : plan_(std::exchange(o.plan_, nullptr)) {}
  FftwPlan& operator=(FftwPlan&& o) noexcept {
    std::swap(plan_, o.plan_);
    return *this;
  }
  FftwPlan(const FftwPlan&) = delete;
  FftwPlan& operator=(const FftwPlan&) = delete;

  explicit operator bool() const { return plan_ != nullptr; }

  void execute() const { Api::execute(plan_); }
  void execute_r2c(Real* in, Complex* out) const { Api::execute_r2c(plan_, in, as_fftw(out)); }
  void execute_c2r(Complex* in, Real* out) const { Api::execute_c2r(plan_, as_fftw(in), out); }
  void execute_r2r(Real* in, Real* out) const { Api::execute_r2r(plan_, in, out); }  // hc2r_columns
  void execute_c2c(Complex* in, Complex* out) const {
    Api::execute_c2c(plan_, as_fftw(in), as_fftw(out));
  }

  // fftw_alignment_of(p): execute_r2c/execute_c2r need the planned buffers' value.
  static int alignment_of(Real* p) { return Api::alignment_of(p); }

  // Destroys the plan (under the planner mutex); the object is then empty.
  void reset();

 private:
  using Raw = typename Api::Plan;
  static typename Api::Complex* as_fftw(Complex* p) {
    return reinterpret_cast<typename Api::Complex*>(p);
  }
  explicit FftwPlan(Raw plan) : plan_(plan) {}
  Raw plan_ = nullptr;
};

extern template class FftwPlan<double>;
extern template class FftwPlan<float>;

}  // namespace windlog::wind
