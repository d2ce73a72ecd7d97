// windlog synth: a wind field from a paper preset or explicit Olesen parameters, as CSV
// (format in docs/synthesis.md).
#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "common/csv_series.hpp"
#include "wind/coherence.hpp"
#include "wind/field.hpp"
#include "wind/lowband.hpp"
#include "wind/models.hpp"
#include "wind/paper_cases.hpp"
#include "wind/profile.hpp"

namespace windlog::cli {
namespace {

// The site and model a synth run uses, resolved from --preset or --params.
struct SynthSite {
  wind::SpectrumModel u_model, v_model;
  double sigma_ms = 0;
  double alpha = 0;  // Table 2 power-law exponent of the terrain
};

int usage(const std::string& message) {
  std::fprintf(stderr, "windlog synth: %s\n", message.c_str());
  return kExitUsage;
}

bool parse_params(const std::string& text, wind::OlesenParams& p) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string field;
  while (std::getline(in, field, ',')) {
    std::size_t used = 0;
    try {
      values.push_back(std::stod(field, &used));
    } catch (const std::exception&) {
      return false;
    }
    while (used < field.size() && field[used] == ' ') ++used;
    if (used != field.size() || !std::isfinite(values.back())) return false;
  }
  if (values.size() != 5) return false;
  p = {values[0], values[1], values[2], values[3], values[4]};
  return true;
}

// Fills `site`, or returns an exit code (kExitUsage) after printing why.
int resolve_site(const SynthOptions& opt, SynthSite& site) {
  if (opt.preset.empty() == opt.params.empty())
    return usage("give exactly one of --preset case1|case2|case3 or --params A,B,alpha,beta,gamma");
  double z = 0, z0 = 0, mean = 0, sigma = 0;
  wind::OlesenParams params;
  if (!opt.preset.empty()) {
    const auto c = wind::paper_case_by_name(opt.preset);
    if (!c) return usage("unknown preset '" + opt.preset + "' (case1, case2, case3)");
    params = c->olesen;
    z = opt.height_m.value_or(c->height_m);
    z0 = opt.roughness_m.value_or(c->roughness_m);
    mean = opt.mean_ms.value_or(c->mean_speed_ms);
    sigma = opt.sigma_ms.value_or(c->sigma_ms);
    const auto terrain = wind::terrain_by_name(c->terrain);
    site.alpha = terrain ? terrain->alpha : wind::terrain_nearest_roughness(z0).alpha;
  } else {
    if (!parse_params(opt.params, params))
      return usage("--params needs five numbers A,B,alpha,beta,gamma, got '" + opt.params + "'");
    if (!opt.mean_ms || !opt.sigma_ms || !opt.height_m || !opt.roughness_m)
      return usage("--params needs --mean, --sigma, --height and --roughness");
    z = *opt.height_m;
    z0 = *opt.roughness_m;
    mean = *opt.mean_ms;
    sigma = *opt.sigma_ms;
    site.alpha = wind::terrain_nearest_roughness(z0).alpha;
  }
  if (!(z > z0) || !(z0 > 0)) return usage("need --height > --roughness > 0");
  if (!(mean > 0)) return usage("--mean must be > 0");
  if (!(sigma >= 0)) return usage("--sigma must be >= 0");
  site.u_model.kind = wind::ModelKind::kOlesen;
  site.u_model.olesen = params;
  site.u_model.height_m = z;
  site.u_model.mean_speed_ms = mean;
  site.u_model.ustar_ms = wind::friction_velocity(mean, z, z0);  // Eq. 2
  site.v_model = site.u_model;
  site.v_model.kind = wind::ModelKind::kKaimalV;  // Eq. 11 with the Eq. 2 u*
  site.sigma_ms = sigma;
  return kExitOk;
}

int write_csv(const wind::Field& field, std::FILE* out) {
  fmt::memory_buffer row;
  auto out_it = std::back_inserter(row);
  fmt::format_to(out_it, "t_s");
  for (std::size_t p = 0; p < field.points; ++p) fmt::format_to(out_it, ",u{}", p);
  for (std::size_t p = 0; p < field.points; ++p) fmt::format_to(out_it, ",v{}", p);
  row.push_back('\n');
  for (std::size_t k = 0; k < field.samples; ++k) {
    fmt::format_to(out_it, "{:.6f}", static_cast<double>(k) * field.dt_s);
    for (std::size_t p = 0; p < field.points; ++p)
      fmt::format_to(out_it, ",{:.4f}", field.u_at(p, k));
    for (std::size_t p = 0; p < field.points; ++p)
      fmt::format_to(out_it, ",{:.4f}", field.v_at(p, k));
    row.push_back('\n');
    if (row.size() > (1u << 16)) {
      if (std::fwrite(row.data(), 1, row.size(), out) != row.size()) return kExitFailure;
      row.clear();
    }
  }
  if (std::fwrite(row.data(), 1, row.size(), out) != row.size()) return kExitFailure;
  return std::fflush(out) == 0 ? kExitOk : kExitFailure;
}

}  // namespace

int run_synth(const SynthOptions& opt) {
  SynthSite site;
  if (int rc = resolve_site(opt, site); rc != kExitOk) return rc;
  if (opt.points < 1) return usage("--points must be >= 1");
  if (opt.samples < 2 || opt.samples % 2 != 0) return usage("--samples must be even and >= 2");
  if (!(opt.dt_s > 0) || !std::isfinite(opt.dt_s)) return usage("--dt must be > 0");
  if (opt.lowcut_hz.has_value() != !opt.measured.empty())
    return usage("--lowcut and --measured go together (Step 3)");
  if (opt.target_height_m && !(*opt.target_height_m > 0))
    return usage("--target-height must be > 0");
  if (!(opt.spacing_m > 0) || !std::isfinite(opt.spacing_m)) return usage("--spacing must be > 0");
  wind::CoherenceModel coherence;
  auto kind = wind::parse_coherence_kind(opt.coherence);
  if (!kind) return usage("--coherence: " + kind.error().message);
  coherence.kind = *kind;
  if (opt.decay) {
    if (coherence.kind != wind::CoherenceKind::kDavenport)
      return usage("--decay sets Davenport's C_u,C_v; it needs --coherence davenport");
    if (auto ok = wind::parse_coherence_decay(*opt.decay, coherence); !ok)
      return usage("--decay: " + ok.error().message);
  }
  auto lateral = wind::parse_lateral_domain(opt.lateral);
  if (!lateral) return usage("--lateral: " + lateral.error().message);

  wind::FieldOptions fo;
  fo.points = static_cast<std::size_t>(opt.points);
  fo.samples = static_cast<std::size_t>(opt.samples);
  fo.dt_s = opt.dt_s;
  fo.spacing_m = opt.spacing_m;
  fo.seed = opt.seed;
  fo.coherence = coherence;
  fo.lateral = *lateral;
  fo.target_sigma_u_ms = site.sigma_ms;
  // sigma_u is what a 1 Hz sensor measured: match it over the band such a sensor sees of this
  // record; at finer dt the model's extra high-frequency variance comes on top.
  if (opt.dt_s < 1.0) fo.sigma_band = {1.0 / (static_cast<double>(fo.samples) * opt.dt_s), 0.5};

  std::vector<double> low_band;
  if (opt.lowcut_hz) {
    auto measured = csv::read_series_file(opt.measured, opt.column);
    if (!measured) return usage(measured.error().describe(opt.measured));
    auto low = wind::measured_low_band(measured->values, opt.measured_dt_s, *opt.lowcut_hz,
                                       fo.samples, fo.dt_s);
    if (!low) return usage(low.error().message);
    low_band = std::move(*low);
    fo.lowcut_hz = *opt.lowcut_hz;
  }

  auto field = wind::synthesize_field(site.u_model, site.v_model, fo, low_band);
  if (!field) return usage(field.error().message);
  const double lowest_hz = 1.0 / (static_cast<double>(fo.samples) * fo.dt_s);
  if (coherence.kind != wind::CoherenceKind::kNone && fo.points > 1 &&
      wind::neighbour_coherence(coherence, fo.spacing_m, lowest_hz, site.u_model.mean_speed_ms,
                                site.u_model.height_m) < wind::kNegligibleCoherence) {
    std::fprintf(stderr,
                 "windlog synth: warning: --spacing %g m is too coarse for this grid: neighbouring "
                 "points are less than %.2f coherent even at its lowest frequency, %.4g Hz, so "
                 "they come out effectively independent\n",
                 fo.spacing_m, wind::kNegligibleCoherence, lowest_hz);
  }
  if (opt.target_height_m)
    wind::scale_field_to_height(*field, site.u_model.height_m, *opt.target_height_m, site.alpha);

  std::FILE* out = stdout;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(nullptr, &std::fclose);
  if (opt.out != "-") {
    file.reset(std::fopen(opt.out.c_str(), "w"));
    if (!file) {
      std::fprintf(stderr, "windlog synth: cannot open %s: %s\n", opt.out.c_str(),
                   std::strerror(errno));
      return kExitFailure;
    }
    out = file.get();
  }
  if (write_csv(*field, out) != kExitOk) {
    std::fprintf(stderr, "windlog synth: write to %s failed\n", opt.out.c_str());
    return kExitFailure;
  }

  double sum = 0, sum_sq = 0;
  for (float x : field->u) sum += static_cast<double>(x);
  const double mean = sum / static_cast<double>(field->u.size());
  for (float x : field->u)
    sum_sq += (static_cast<double>(x) - mean) * (static_cast<double>(x) - mean);
  std::fprintf(stderr,
               "windlog synth: %zu points x %zu samples at dt %g s (%g s) -> %s; "
               "u mean %.3f m/s, sigma_u %.3f m/s (u* %.3f m/s, target sigma %.3f m/s)\n",
               field->points, field->samples, field->dt_s,
               field->dt_s * static_cast<double>(field->samples), opt.out.c_str(), mean,
               std::sqrt(sum_sq / static_cast<double>(field->u.size())), site.u_model.ustar_ms,
               site.sigma_ms);
  if (field->torus_points == 0) {
    std::fprintf(stderr, "windlog synth: coherence none: independent points\n");
  } else {
    std::fprintf(stderr,
                 "windlog synth: coherence %s (C_u %g, C_v %g), %s lateral domain, spacing %g m, "
                 "embedding torus %zu points, clipped eigenvalues u %zu v %zu of %zu rows each\n",
                 std::string(wind::coherence_kind_name(coherence.kind)).c_str(), coherence.decay_u,
                 coherence.decay_v, std::string(wind::lateral_domain_name(fo.lateral)).c_str(),
                 fo.spacing_m, field->torus_points, field->embedding[0].clipped,
                 field->embedding[1].clipped, field->embedding[0].rows);
  }
  return kExitOk;
}

}  // namespace windlog::cli
