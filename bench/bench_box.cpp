// The turbulence box of TurbSim's benchmark case (31 x 31 points at 5 m, 630 s at dt 0.05 s =
// 12,600 steps, IEC Kaimal NTM class B at U_hub 15 m/s, hub 90 m, IEC coherence on u, v, w),
// single-threaded:
//   BM_Box31x31Bts       generate_box() plus writing the .bts (the figure compared with TurbSim,
//                        which took 113 s for this case on this kind of machine; target >= 20x);
//   BM_Box31x31Generate  generate_box() alone;
//   BM_BoxFftOnly31x31   only the transforms the box needs, on cache-resident buffers: per
//                        component, 6,300 pruned 2-D FFTs of the 60 x 60 torus (rows, then the 31
//                        kept columns) and 961 c2r of 12,600 points: the limit of the method.
// scripts/bench prints the medians and their ratios; docs/performance.md discusses them.
#include <benchmark/benchmark.h>

#include <unistd.h>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <string>

#include "boxfile/bts.hpp"
#include "wind/box.hpp"
#include "wind/box_spectra.hpp"
#include "wind/fftw.hpp"

namespace {

using namespace windlog::wind;

constexpr std::size_t kPoints = 31, kSteps = 12600;
constexpr double kSpacingM = 5.0, kDtS = 0.05, kHubM = 90.0, kHubSpeedMs = 15.0;

BoxSpec bench_spec() {
  BoxSpec s;
  s.n1 = s.n2 = kPoints;
  s.d1_m = s.d2_m = kSpacingM;
  s.nt = kSteps;
  s.dt_s = kDtS;
  s.hub_height_m = kHubM;
  s.hub_speed_ms = kHubSpeedMs;
  s.z_bottom_m = kHubM - 0.5 * kSpacingM * (kPoints - 1);
  set_iec_kaimal_spectra(iec_kaimal(IecClass::kB, kHubSpeedMs, kHubM), s);
  for (auto& c : s.coherence) c.kind = CoherenceKind::kIec;
  return s;
}

void BM_Box31x31Bts(benchmark::State& state) {
  const BoxSpec spec = bench_spec();
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("windlog-bench-box-" + std::to_string(getpid()) + ".bts"))
                               .string();
  std::uint64_t seed = 1;
  for (auto _ : state) {
    auto box = generate_box(spec, seed++);
    if (!box) state.SkipWithError(box.error().message.c_str());
    auto written = windlog::boxfile::write_bts(path, *box, {"bench"});
    if (!written) state.SkipWithError(written.error().message.c_str());
  }
  std::filesystem::remove(path);
}
BENCHMARK(BM_Box31x31Bts)->Unit(benchmark::kSecond)->UseRealTime();

void BM_Box31x31Generate(benchmark::State& state) {
  const BoxSpec spec = bench_spec();
  std::uint64_t seed = 1;
  for (auto _ : state) {
    auto box = generate_box(spec, seed++);
    benchmark::DoNotOptimize(box);
  }
}
BENCHMARK(BM_Box31x31Generate)->Unit(benchmark::kSecond)->UseRealTime();

void BM_BoxFftOnly31x31(benchmark::State& state) {
  using Cf = std::complex<float>;
  constexpr std::size_t kTorus = 60, kBins = kSteps / 2, kChunk = 4;
  FftwBuffer<Cf> z(kChunk * kTorus * kTorus), lateral(kChunk * kTorus * kTorus);
  FftwBuffer<Cf> spectrum(kSteps / 2 + 1 + 8);
  for (std::size_t i = 0; i < z.size(); ++i) z[i] = {1.0f, 0.5f};
  for (std::size_t i = 0; i < spectrum.size(); ++i) spectrum[i] = {0.1f, 0.0f};
  const auto along1 = FftwPlan<float>::c2c_strided(kTorus, 1, kChunk * kTorus, kTorus, z.data(),
                                                   lateral.data(), FFTW_BACKWARD, FFTW_ESTIMATE);
  const auto along2 = FftwPlan<float>::c2c_strided(kTorus, kTorus, kPoints, 1, lateral.data(),
                                                   lateral.data(), FFTW_BACKWARD, FFTW_ESTIMATE);
  auto* real = reinterpret_cast<float*>(spectrum.data());
  const auto time = FftwPlan<float>::c2r(kSteps, spectrum.data(), real, FFTW_ESTIMATE);
  for (auto _ : state) {
    for (int c = 0; c < 3; ++c) {
      for (std::size_t k = 0; k < kBins; k += kChunk) {
        along1.execute();
        for (std::size_t j = 0; j < kChunk; ++j) {
          Cf* out = lateral.data() + j * kTorus * kTorus;
          along2.execute_c2c(out, out);
        }
      }
      for (std::size_t p = 0; p < kPoints * kPoints; ++p) {
        time.execute_c2r(spectrum.data(), real);
        spectrum[0] = {0.1f, 0.0f};
      }
    }
    benchmark::DoNotOptimize(real[0]);
  }
}
BENCHMARK(BM_BoxFftOnly31x31)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
