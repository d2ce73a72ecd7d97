#include "bench/support/paper_windows.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "wind/models.hpp"
#include "wind/paper_cases.hpp"
#include "wind/profile.hpp"
#include "wind/synthesis.hpp"

namespace windlog::bench {
namespace {

constexpr int kFormatVersion = 1;

windlog::Unexpected<std::string> fail(std::string why) {
  return windlog::unexpected(std::move(why));
}

}  // namespace

windlog::Expected<WindowsFile, std::string> make_paper_windows() {
  using namespace windlog::wind;
  WindowsFile file;
  wind::Synthesizer synth(kWindowSamples);
  for (const PaperCase& c : paper_cases()) {
    const SpectrumModel table3{ModelKind::kOlesen, c.olesen, c.height_m, c.mean_speed_ms,
                               friction_velocity(c.mean_speed_ms, c.height_m, c.roughness_m)};
    const auto truth =
        scale_model_to_sigma(table3, c.sigma_ms, SigmaBand{}, kWindowSamples, kWindowDt_s);
    if (!truth) return fail(std::string(c.name) + ": " + truth.error().message);
    PaperWindows w;
    w.case_name = std::string(c.name);
    w.height_m = c.height_m;
    w.roughness_m = c.roughness_m;
    w.mean_speed_ms = c.mean_speed_ms;
    w.sigma_ms = c.sigma_ms;
    const double df_hz = 1.0 / (static_cast<double>(kWindowSamples) * kWindowDt_s);
    for (std::size_t k = 1; k <= kWindowSamples / 2; ++k)
      w.truth_psd.push_back(truth->psd(static_cast<double>(k) * df_hz));

    SynthesisOptions so;
    so.samples = kWindowSamples;
    so.dt_s = kWindowDt_s;
    so.target_sigma_ms = c.sigma_ms;
    so.mean_ms = c.mean_speed_ms;
    for (int s = 0; s < kWindowsPerCase; ++s) {
      so.seed = kFirstWindowSeed + static_cast<std::uint64_t>(s);
      std::vector<double> series(kWindowSamples);
      if (auto ok = synth.synthesize(table3, so, series); !ok)
        return fail(std::string(c.name) + " seed " + std::to_string(so.seed) + ": " +
                    ok.error().message);
      w.seeds.push_back(so.seed);
      w.speed_ms.push_back(std::move(series));
    }
    file.cases.push_back(std::move(w));
  }
  return file;
}

windlog::Expected<void, std::string> write_windows(const WindowsFile& w, const std::string& path) {
  nlohmann::json j;
  j["format"] = "windlog-bench-windows";
  j["version"] = kFormatVersion;
  j["samples"] = w.samples;
  j["dt_s"] = w.dt_s;
  j["cases"] = nlohmann::json::array();
  for (const auto& c : w.cases) {
    nlohmann::json jc{{"name", c.case_name},          {"height_m", c.height_m},
                      {"roughness_m", c.roughness_m}, {"mean_speed_ms", c.mean_speed_ms},
                      {"sigma_ms", c.sigma_ms},       {"truth_psd", c.truth_psd}};
    jc["windows"] = nlohmann::json::array();
    for (std::size_t i = 0; i < c.speed_ms.size(); ++i)
      jc["windows"].push_back({{"seed", c.seeds[i]}, {"speed_ms", c.speed_ms[i]}});
    j["cases"].push_back(std::move(jc));
  }
  std::ofstream out(path, std::ios::trunc);
  if (!out) return fail(path + ": cannot open for writing");
  out << j.dump() << '\n';  // nlohmann prints doubles round-trip exact
  out.close();
  if (!out) return fail(path + ": write failed");
  return {};
}

windlog::Expected<WindowsFile, std::string> read_windows(const std::string& path) {
  std::ifstream in(path);
  if (!in) return fail(path + ": cannot open");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return fail(path + ": not valid JSON");
  try {
    if (j.at("format") != "windlog-bench-windows" || j.at("version") != kFormatVersion)
      return fail(path + ": not a version-1 windlog bench windows file");
    WindowsFile w;
    w.samples = j.at("samples").get<std::size_t>();
    w.dt_s = j.at("dt_s").get<double>();
    for (const auto& jc : j.at("cases")) {
      PaperWindows c;
      c.case_name = jc.at("name").get<std::string>();
      c.height_m = jc.at("height_m").get<double>();
      c.roughness_m = jc.at("roughness_m").get<double>();
      c.mean_speed_ms = jc.at("mean_speed_ms").get<double>();
      c.sigma_ms = jc.at("sigma_ms").get<double>();
      c.truth_psd = jc.at("truth_psd").get<std::vector<double>>();
      for (const auto& jw : jc.at("windows")) {
        c.seeds.push_back(jw.at("seed").get<std::uint64_t>());
        c.speed_ms.push_back(jw.at("speed_ms").get<std::vector<double>>());
        if (c.speed_ms.back().size() != w.samples)
          return fail(path + ": " + c.case_name + " has a window of the wrong length");
      }
      w.cases.push_back(std::move(c));
    }
    return w;
  } catch (const nlohmann::json::exception& e) {
    return fail(path + ": " + e.what());
  }
}

windlog::Expected<WindowsFile, std::string> load_bench_windows() {
  if (const char* path = std::getenv("WINDLOG_BENCH_WINDOWS"); path && *path)
    return read_windows(path);
  return make_paper_windows();
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

}  // namespace windlog::bench
