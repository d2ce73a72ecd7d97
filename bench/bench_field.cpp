// Field synthesis against the FFT limit: BM_Field64x8192 makes u and v at 64 points x
// 8192 samples (random numbers, spectrum weights, transforms and float output included);
// BM_FftwOnly64x8192 runs only the same 128 transforms of the same kind the field uses (one
// single-precision fftwf c2r plan of 8192 points, FFTW_MEASURE, executed once per point and
// component), on one cache-resident buffer pair, so the ratio of the two medians is the
// field's overhead over the transform-only time. Target: <= 1.5x.
// BM_CoherentField64x8192 is the same field with Davenport lateral coherence (0.5 m spacing),
// made by circulant embedding (wind/field_coherent.hpp): its ratio to BM_Field64x8192 is what
// coherence costs (target <= 2.5x); bench/baseline_veers.py is the Cholesky-per-frequency
// (Veers 1988, TurbSim) equivalent.
// The *Estimate pair repeats field and reference with FFTW_ESTIMATE plans (each forgets FFTW's
// wisdom first, so it really gets the estimated plan): slower transforms, hence a smaller ratio.
//
// A reproducible reference. FFTW_MEASURE times candidate algorithms while planning, so on a
// shared machine two processes can choose different plans for the same 8192-point c2r: the
// transform-only time moved between runs (1.06 ms and 1.47 ms were seen), and the ratio with
// it. With WINDLOG_FFTW_WISDOM=FILE in the environment every FFTW_MEASURE benchmark imports
// FILE before it plans, so FFTW rebuilds the recorded plans instead of timing candidates, and
// afterwards writes the process's wisdom back to FILE when planning added to it (the first
// run, or a benchmark whose transforms FILE lacked). Both sides of the ratio, and every run
// that shares FILE, therefore execute identical plans. scripts/bench keeps FILE in the build
// tree's bench cache and copies it into bench/results.json; delete it to plan afresh (after a
// change of machine or FFTW). Without the variable the benchmarks plan as before: the field
// first, the reference then reusing its plan from FFTW's in-process wisdom. A fixed plan does
// not remove the shared machine's own noise (with one plan the transform-only median still
// spanned 1.16-1.31 ms over runs on a 2-core EPYC), so scripts/bench also interleaves the
// repetitions of the benchmarks: a slow spell then falls on both sides of a ratio.
#include <benchmark/benchmark.h>
#include <fftw3.h>

#include <algorithm>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "wind/fftw.hpp"
#include "wind/field.hpp"
#include "wind/models.hpp"
#include "wind/paper_cases.hpp"

namespace {

constexpr std::size_t kPoints = 64;
constexpr std::size_t kSamples = 8192;
constexpr double kCoherentSpacingM = 0.5;

// FFTW's planner is not thread-safe and FftwPlan's mutex is private to wind/; these run on the
// benchmark's only thread, never while a plan is being made.
const char* wisdom_path() {
  const char* path = std::getenv("WINDLOG_FFTW_WISDOM");
  return path != nullptr && *path != '\0' ? path : nullptr;
}

// The lines of a wisdom text, sorted: FFTW exports the same wisdom in an order that depends on
// how it was accumulated, so texts are compared as sets of lines.
std::vector<std::string> wisdom_lines(std::istream& in) {
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::sort(lines.begin(), lines.end());
  return lines;
}

// Before planning: the process's wisdom becomes exactly FILE's, before every FFTW_MEASURE
// benchmark rather than once, because the *Estimate benchmarks forget it and then record their
// estimated plans as wisdom of their own, which must not end up in FILE (the repetitions of
// different benchmarks may be interleaved).
void import_shared_wisdom() {
  const char* path = wisdom_path();
  if (path == nullptr) return;
  fftwf_forget_wisdom();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return;  // the first run: plan, then export
  if (fftwf_import_wisdom_from_filename(path) == 0)
    std::fprintf(stderr, "bench_field: cannot import FFTW wisdom from %s; planning afresh\n", path);
}

// After planning: FILE gets the process's wisdom when planning added to it (written beside
// it, then renamed, so that a reader never sees half a file).
void export_shared_wisdom() {
  const char* path = wisdom_path();
  if (path == nullptr) return;
  const std::unique_ptr<char, decltype(&std::free)> now(fftwf_export_wisdom_to_string(),
                                                        &std::free);
  if (now == nullptr) return;
  std::ifstream file(path);
  std::istringstream text(now.get());
  if (file && wisdom_lines(file) == wisdom_lines(text)) return;
  const std::string tmp = std::string(path) + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << now.get();
    if (!out) {
      std::fprintf(stderr, "bench_field: cannot write FFTW wisdom to %s\n", tmp.c_str());
      return;
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) std::fprintf(stderr, "bench_field: cannot write FFTW wisdom to %s\n", path);
}

windlog::wind::SpectrumModel case1_model(windlog::wind::ModelKind kind) {
  return windlog::wind::paper_case_model(*windlog::wind::paper_case_by_name("case1"), kind);
}

// new_model: every field has a slightly different mean speed, so the generator recomputes its
// tables (amplitudes and, with coherence, the embedding's eigenvalue scales) every time, as the
// Veers baseline refactors its matrices every field; the fair twin of that baseline.
void field(benchmark::State& state, windlog::wind::FftPlanning planning,
           windlog::wind::CoherenceKind coherence, bool new_model = false) {
  using namespace windlog::wind;
  const bool measure = planning == FftPlanning::kMeasure;
  if (measure) import_shared_wisdom();
  auto gen = FieldGenerator::create(kPoints, kSamples, planning);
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
  opt.coherence.kind = coherence;
  if (coherence != CoherenceKind::kNone) opt.spacing_m = kCoherentSpacingM;
  Field field;
  // One untimed field first: the generator makes its tables (amplitudes, the coherent path's
  // plans and eigenvalue scales) on first use and keeps them, as the daemon's generator does.
  if (!gen->generate(u, v, opt, {}, field)) {
    state.SkipWithError("generate failed");
    return;
  }
  if (measure) export_shared_wisdom();
  SpectrumModel uu = u, vv = v;
  for (auto _ : state) {
    ++opt.seed;
    if (new_model) {
      // Alternating +-0.1 %: a new model every field, the same wind on average.
      uu.mean_speed_ms = vv.mean_speed_ms = u.mean_speed_ms * (opt.seed % 2 == 0 ? 1.001 : 0.999);
    }
    if (!gen->generate(uu, vv, opt, {}, field)) {
      state.SkipWithError("generate failed");
      return;
    }
    benchmark::DoNotOptimize(field.u.data());
    benchmark::DoNotOptimize(field.v.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(2 * kPoints * kSamples));
  if (coherence != CoherenceKind::kNone) {
    state.counters["torus_points"] = static_cast<double>(field.torus_points);
    state.counters["clipped"] =
        static_cast<double>(field.embedding[0].clipped + field.embedding[1].clipped);
  }
}

void fftw_only(benchmark::State& state, unsigned flags) {
  const bool measure = flags == FFTW_MEASURE;
  if (measure) import_shared_wisdom();
  const std::size_t bins = kSamples / 2 + 1;
  windlog::wind::FftwBuffer<std::complex<float>> spectrum(bins);
  windlog::wind::FftwBuffer<float> series(kSamples);
  const auto plan =
      windlog::wind::FftwPlan<float>::c2r(kSamples, spectrum.data(), series.data(), flags);
  if (measure) export_shared_wisdom();
  // Zeros stay zeros through the destroyed-input c2r, so every run sees the same finite data.
  for (std::size_t i = 0; i < bins; ++i) spectrum[i] = 0.0f;
  for (auto _ : state) {
    for (std::size_t p = 0; p < 2 * kPoints; ++p) {  // u and v at every point
      plan.execute();
      benchmark::DoNotOptimize(series.data());
    }
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(2 * kPoints * kSamples));
}

// FFTW_MEASURE: the field plans first and the reference then gets the same algorithm from
// FFTW's wisdom (the shared file's, or the process's own).
void BM_Field64x8192(benchmark::State& state) {
  field(state, windlog::wind::FftPlanning::kMeasure, windlog::wind::CoherenceKind::kNone);
}
BENCHMARK(BM_Field64x8192)->Unit(benchmark::kMillisecond);

// Registered next to its independent-point twin so that the two run side by side.
void BM_CoherentField64x8192(benchmark::State& state) {
  field(state, windlog::wind::FftPlanning::kMeasure, windlog::wind::CoherenceKind::kDavenport);
}
BENCHMARK(BM_CoherentField64x8192)->Unit(benchmark::kMillisecond);

// The coherent field with a new model (so new coherence tables) every field: what the Veers
// baseline, which refactors its matrices every field, is compared with.
void BM_CoherentField64x8192NewModel(benchmark::State& state) {
  field(state, windlog::wind::FftPlanning::kMeasure, windlog::wind::CoherenceKind::kDavenport,
        /*new_model=*/true);
}
BENCHMARK(BM_CoherentField64x8192NewModel)->Unit(benchmark::kMillisecond);

void BM_FftwOnly64x8192(benchmark::State& state) {
  fftw_only(state, FFTW_MEASURE);
}
BENCHMARK(BM_FftwOnly64x8192)->Unit(benchmark::kMillisecond);

void BM_Field64x8192Estimate(benchmark::State& state) {
  fftwf_forget_wisdom();
  field(state, windlog::wind::FftPlanning::kEstimate, windlog::wind::CoherenceKind::kNone);
}
BENCHMARK(BM_Field64x8192Estimate)->Unit(benchmark::kMillisecond);

void BM_FftwOnly64x8192Estimate(benchmark::State& state) {
  fftwf_forget_wisdom();
  fftw_only(state, FFTW_ESTIMATE);
}
BENCHMARK(BM_FftwOnly64x8192Estimate)->Unit(benchmark::kMillisecond);

}  // namespace
