// Field synthesis against the FFT limit (issue #7): BM_Field64x8192 makes u and v at 64 points x
// 8192 samples (random numbers, spectrum weights, transforms and float output included);
// BM_FftwOnly64x8192 runs only the same 128 transforms with the same plan type the field uses
// (one FFTW_ESTIMATE c2r plan of 8192 points, executed once per point and component on one
// cache-resident buffer pair, as FieldGenerator does), so the ratio of the two medians is the
// overhead over the transform-only time. Target: <= 1.5x.
#include <benchmark/benchmark.h>
#include <fftw3.h>

#include <complex>

#include "wind/field.hpp"
#include "wind/models.hpp"
#include "wind/paper_cases.hpp"

namespace {

constexpr std::size_t kPoints = 64;
constexpr std::size_t kSamples = 8192;

windlog::wind::SpectrumModel case1_model(windlog::wind::ModelKind kind) {
  return windlog::wind::paper_case_model(*windlog::wind::paper_case_by_name("case1"), kind);
}

void BM_Field64x8192(benchmark::State& state) {
  using namespace windlog::wind;
  auto gen = FieldGenerator::create(kPoints, kSamples);
  if (!gen) {
    state.SkipWithError(gen.error().message.c_str());
    return;
  }
  const SpectrumModel u = case1_model(ModelKind::kOlesen);
  const SpectrumModel v = case1_model(ModelKind::kKaimalV);
  FieldOptions opt;
  opt.points = kPoints;
  opt.samples = kSamples;
  opt.dt_s = 1.0 / 60.0;
  opt.target_sigma_u_ms = 1.1;
  Field field;
  for (auto _ : state) {
    ++opt.seed;
    if (!gen->generate(u, v, opt, {}, field)) {
      state.SkipWithError("generate failed");
      return;
    }
    benchmark::DoNotOptimize(field.u.data());
    benchmark::DoNotOptimize(field.v.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(2 * kPoints * kSamples));
}
BENCHMARK(BM_Field64x8192)->Unit(benchmark::kMillisecond);

void BM_FftwOnly64x8192(benchmark::State& state) {
  const std::size_t bins = kSamples / 2 + 1;
  auto* spectrum = fftw_alloc_complex(bins);
  double* series = fftw_alloc_real(kSamples);
  fftw_plan plan =
      fftw_plan_dft_c2r_1d(static_cast<int>(kSamples), spectrum, series, FFTW_ESTIMATE);
  // Zeros stay zeros through the destroyed-input c2r, so every run sees the same finite data.
  for (std::size_t i = 0; i < bins; ++i) spectrum[i][0] = spectrum[i][1] = 0.0;
  for (auto _ : state) {
    for (std::size_t p = 0; p < 2 * kPoints; ++p) {  // u and v at every point
      fftw_execute(plan);
      benchmark::DoNotOptimize(series);
    }
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(2 * kPoints * kSamples));
  fftw_destroy_plan(plan);
  fftw_free(spectrum);
  fftw_free(series);
}
BENCHMARK(BM_FftwOnly64x8192)->Unit(benchmark::kMillisecond);

}  // namespace
