// windlog box: u, v and w on a y-z grid (or an x-y texture plane) for other tools, from the
// IEC Kaimal model or a recorded session's fit (docs/boxes.md; formats in docs/box-formats.md).
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "boxfile/bts.hpp"
#include "boxfile/hawc2.hpp"
#include "boxfile/texture.hpp"
#include "cli/box_session.hpp"
#include "cli/commands.hpp"
#include "cli/pair_option.hpp"
#include "cli/progress_bar.hpp"
#include "cli/store_cli.hpp"
#include "wind/box.hpp"
#include "wind/box_spectra.hpp"
#include "wind/lowband.hpp"
#include "wind/profile.hpp"

namespace windlog::cli {
namespace {

constexpr double kDefaultHubSpeedMs = 15.0;  // I_ref is defined at 15 m/s
constexpr double kDefaultAlpha = 0.2;        // IEC NTM power law (TurbSim's default PLExp)
constexpr double kDefaultRoughnessM = 0.03;

int usage(const std::string& message) {
  std::fprintf(stderr, "windlog box: %s\n", message.c_str());
  return kExitUsage;
}

std::optional<std::size_t> available_memory_bytes() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  std::size_t kib = 0;
  std::string unit;
  while (in >> key >> kib >> unit)
    if (key == "MemAvailable:") return kib * 1024;
  return std::nullopt;
}

struct Geometry {
  std::size_t n1 = 0, n2 = 0, nt = 0;
  double d1 = 0, d2 = 0, hub = 0, dt = 0;
};

int resolve_geometry(const BoxCommandOptions& opt, bool texture, Geometry& g) {
  const std::string grid = opt.grid.value_or(texture ? "64x64" : "31x31");
  const std::string spacing = opt.spacing.value_or(texture ? "2" : "5");
  // Both sizes are always given: one number would be ambiguous between a square and a line.
  const auto sizes = grid.find('x') == std::string::npos ? std::nullopt : parse_pair<long>(grid);
  if (!sizes || sizes->first < 1 || sizes->second < 1 || (sizes->first == 1 && sizes->second == 1))
    return usage("--grid needs NYxNZ, two whole numbers >= 1 with at least 2 points, got '" + grid +
                 "'");
  if (sizes->first > 4096 || sizes->second > 4096)
    return usage("--grid is limited to 4096 points a side");
  g.n1 = static_cast<std::size_t>(sizes->first);
  g.n2 = static_cast<std::size_t>(sizes->second);
  const auto spacings = parse_pair<double>(spacing);
  const auto positive = [](double d) { return std::isfinite(d) && d > 0; };
  if (!spacings || !positive(spacings->first) || !positive(spacings->second))
    return usage("--spacing needs DYxDZ or D, positive metres, got '" + spacing + "'");
  g.d1 = spacings->first;
  g.d2 = spacings->second;
  g.hub = opt.hub_height_m.value_or(texture ? 10.0 : 90.0);
  g.dt = opt.dt_s.value_or(texture ? 0.25 : 0.05);
  const double duration = opt.duration_s.value_or(texture ? 64.0 : 630.0);
  if (!std::isfinite(g.hub) || g.hub <= 0) return usage("--hub-height must be > 0 m");
  if (!std::isfinite(g.dt) || g.dt <= 0)
    return usage(fmt::format("--dt must be > 0 s, got {}", g.dt));
  if (!std::isfinite(duration) || duration <= 0)
    return usage(fmt::format("--duration must be > 0 s, got {}", duration));
  const double steps = std::ceil(duration / g.dt - 1e-9);
  if (steps < 4)
    return usage(fmt::format("--duration {} s at --dt {} s is under 4 steps", duration, g.dt));
  if (steps > 1e8) return usage("--duration / --dt exceeds 1e8 steps");
  g.nt = static_cast<std::size_t>(steps);
  g.nt += g.nt % 2;  // the inverse FFT wants an even count: round up one step
  if (texture && (g.n1 % 2 != 0 || g.n2 % 2 != 0))
    return usage("a texture tiles, so both --grid sizes must be even, got '" + grid + "'");
  return kExitOk;
}

std::string sigma_text(const wind::Box& box, double sigma[3]) {
  for (int c = 0; c < box.components; ++c) {
    double sum = 0, sum2 = 0;
    for (std::size_t i2 = 0; i2 < box.n2; ++i2)
      for (std::size_t i1 = 0; i1 < box.n1; ++i1) {
        const float* x = box.series(c, i1, i2);
        for (std::size_t t = 0; t < box.nt; ++t) {
          const auto v = static_cast<double>(x[t]);
          sum += v;
          sum2 += v * v;
        }
      }
    const double n = static_cast<double>(box.n1 * box.n2 * box.nt);
    sigma[c] = std::sqrt(std::max(0.0, sum2 / n - (sum / n) * (sum / n)));
  }
  std::string text;
  const char* names = "uvw";
  for (int c = 0; c < box.components; ++c)
    text += fmt::format("{}{} {:.3f}", c ? ", " : "", names[c], sigma[c]);
  return text + " m/s";
}

int run_read(const BoxCommandOptions& opt) {
  auto file = boxfile::read_bts(*opt.read);
  if (!file) {
    std::fprintf(stderr, "windlog box: %s\n", file.error().message.c_str());
    return kExitUsage;
  }
  const auto j = boxfile::bts_summary_json(file->header, file->box);
  if (opt.json) {
    print_json(j);
    return kExitOk;
  }
  const auto& h = file->header;
  std::printf("%s: TurbSim full field, ID %d (%s), %d x %d points (y x z) + %d tower, %d steps\n",
              opt.read->c_str(), h.id, h.periodic() ? "periodic" : "not periodic", h.ny, h.nz,
              h.n_tower, h.nt);
  std::printf("dy %g m, dz %g m, dt %g s, U_hub %g m/s at %g m, bottom row at %g m\n",
              static_cast<double>(h.dy_m), static_cast<double>(h.dz_m), static_cast<double>(h.dt_s),
              static_cast<double>(h.u_hub_ms), static_cast<double>(h.z_hub_m),
              static_cast<double>(h.z_bottom_m));
  std::printf("description: %s\n", h.description.c_str());
  std::printf("%-9s %10s %10s %10s %10s\n", "component", "mean", "sigma", "min", "max");
  for (const char* c : {"u", "v", "w"}) {
    const auto& st = j["statistics"][c];
    std::printf("%-9s %10.4f %10.4f %10.4f %10.4f\n", c, st["mean"].get<double>(),
                st["sigma"].get<double>(), st["min"].get<double>(), st["max"].get<double>());
  }
  return kExitOk;
}

}  // namespace

int run_box(const BoxCommandOptions& opt) {
  if (opt.read) return run_read(opt);
  if (opt.format != "bts" && opt.format != "hawc2" && opt.format != "texture")
    return usage("--format must be bts, hawc2 or texture, got '" + opt.format + "'");
  if (opt.out.empty()) return usage("--out PATH is required");
  const bool texture = opt.format == "texture";
  if (opt.model.empty() == !opt.session.has_value())
    return usage("give exactly one of --model iec-kaimal or --session ID");
  if (!opt.model.empty() && opt.model != "iec-kaimal")
    return usage("--model must be iec-kaimal, got '" + opt.model + "'");
  if (opt.constrain_low_band && !opt.session) return usage("--constrain-low-band needs --session");
  if (opt.fit_id && !opt.session) return usage("--fit needs --session");
  Geometry g;
  if (int rc = resolve_geometry(opt, texture, g); rc != kExitOk) return rc;

  wind::BoxSpec spec;
  spec.plane = texture ? wind::BoxPlane::kHorizontal : wind::BoxPlane::kVertical;
  spec.n1 = g.n1;
  spec.n2 = g.n2;
  spec.d1_m = g.d1;
  spec.d2_m = g.d2;
  spec.nt = g.nt;
  spec.dt_s = g.dt;
  spec.hub_height_m = g.hub;
  spec.components = texture ? 2 : 3;
  // TurbSim's geometry: the grid's top is at hub + min(W, H) / 2 (centred when W >= H).
  const double width = g.d1 * static_cast<double>(g.n1 - 1);
  const double height = g.d2 * static_cast<double>(g.n2 - 1);
  spec.z_bottom_m = g.hub + 0.5 * std::min(width, height) - height;
  if (!texture && !(spec.z_bottom_m > 0))
    return usage(fmt::format(
        "the grid reaches the ground (bottom row at {:.2f} m): raise --hub-height or shrink "
        "--grid/--spacing",
        spec.z_bottom_m));
  const auto coherence = wind::parse_coherence_kind(opt.coherence);
  if (!coherence) return usage(coherence.error().message);
  if (opt.coherence_vw != "same" && opt.coherence_vw != "none")
    return usage("--coherence-vw must be same or none, got '" + opt.coherence_vw + "'");
  for (int c = 0; c < 3; ++c)
    spec.coherence[c].kind =
        c > 0 && opt.coherence_vw == "none" ? wind::CoherenceKind::kNone : *coherence;
  if (opt.profile != "power" && opt.profile != "log")
    return usage("--profile must be power or log, got '" + opt.profile + "'");
  spec.profile = opt.profile == "log" ? wind::BoxProfile::kLog : wind::BoxProfile::kPower;

  std::string model_text;
  if (opt.session) {
    auto m = load_box_session(opt.db, *opt.session, opt.fit_id, opt.constrain_low_band);
    if (!m) return usage(m.error());
    spec.profile_alpha = opt.alpha.value_or(m->alpha);
    spec.profile_roughness_m = opt.roughness_m.value_or(m->roughness_m);
    // Eq. 1 from the sensor to the hub with the site's exponent.
    spec.hub_speed_ms =
        wind::power_law_speed(m->sensor_speed_ms, m->sensor_height_m, g.hub, spec.profile_alpha);
    wind::set_session_spectra(m->spectra, spec);
    if (opt.constrain_low_band) {
      if (texture) return usage("--constrain-low-band is for bts and hawc2 boxes");
      auto low = wind::measured_low_band(m->speeds_ms, m->sensor_dt_s, opt.cutoff_hz, g.nt, g.dt);
      if (!low) return usage(low.error().message);
      wind::BoxLowBand lb;
      lb.series = std::move(*low);
      // The recorded series is the sensor's: scale it to the hub as the mean is scaled.
      for (double& x : lb.series) x *= spec.hub_speed_ms / m->sensor_speed_ms;
      lb.cutoff_hz = opt.cutoff_hz;
      lb.index1 = (g.n1 - 1) / 2;
      lb.index2 = static_cast<std::size_t>(std::clamp(std::lround((g.hub - spec.z_bottom_m) / g.d2),
                                                      0L, static_cast<long>(g.n2) - 1));
      spec.low_band = std::move(lb);
    }
    model_text = fmt::format("session {} fit {} (Olesen u, Kaimal v and w)", m->session, m->fit_id);
  } else {
    const auto cls = wind::parse_iec_class(opt.iec_class);
    if (!cls) return usage("--class must be A, B or C, got '" + opt.iec_class + "'");
    spec.hub_speed_ms = opt.hub_speed_ms.value_or(kDefaultHubSpeedMs);
    if (!std::isfinite(spec.hub_speed_ms) || spec.hub_speed_ms <= 0)
      return usage("--uhub must be > 0 m/s");
    spec.profile_alpha = opt.alpha.value_or(kDefaultAlpha);
    spec.profile_roughness_m = opt.roughness_m.value_or(kDefaultRoughnessM);
    wind::set_iec_kaimal_spectra(wind::iec_kaimal(*cls, spec.hub_speed_ms, g.hub), spec);
    model_text = "IEC 61400-1 ed. 3 Kaimal NTM class " + opt.iec_class;
  }
  if (!std::isfinite(spec.profile_alpha)) return usage("--alpha must be a number");
  if (auto ok = wind::check_box_spec(spec); !ok) return usage(ok.error().message);

  const std::size_t need = wind::box_memory_bytes(spec);
  if (const auto avail = available_memory_bytes(); avail && need > *avail)
    return usage(fmt::format(
        "the box needs {} MiB and {} MiB are available: shorten --duration, coarsen --dt or "
        "shrink --grid",
        need >> 20, *avail >> 20));

  ProgressBar bar("box", 1000);
  auto box = wind::generate_box(
      spec, opt.seed, [&](double f) { bar.update(static_cast<std::uint64_t>(f * 1000)); });
  bar.finish();
  if (!box) {
    std::fprintf(stderr, "windlog box: %s\n", box.error().message.c_str());
    return kExitFailure;
  }
  double clipped = 0;
  for (int c = 0; c < spec.components; ++c)
    clipped = std::max(clipped, box->embedding[c].clipped_fraction);
  double sigma[3] = {0, 0, 0};
  const std::string sigmas = sigma_text(*box, sigma);
  const std::string description = fmt::format(
      "windlog box: {}, U_hub {:.2f} m/s, coherence {}/{}, seed {}, clipped variance {:.1e}",
      model_text, spec.hub_speed_ms, opt.coherence, opt.coherence_vw, opt.seed, clipped);

  Expected<void, boxfile::BoxFileError> written;
  if (opt.format == "bts") {
    auto r = boxfile::write_bts(opt.out, *box, boxfile::BtsOptions{description});
    if (!r) written = unexpected(r.error());
  } else if (opt.format == "hawc2") {
    boxfile::Hawc2Options h;
    h.alpha = spec.profile_alpha;
    h.roughness_m = spec.profile_roughness_m;
    auto r = boxfile::write_hawc2(opt.out, *box, h);
    if (!r) written = unexpected(r.error());
  } else {
    boxfile::TextureOptions t;
    auto r = boxfile::write_texture(opt.out, *box, t);
    if (!r) written = unexpected(r.error());
  }
  if (!written) {
    std::fprintf(stderr, "windlog box: %s\n", written.error().message.c_str());
    return kExitFailure;
  }
  std::fprintf(stderr,
               "windlog box: %zux%zu points at %gx%g m, %zu steps of %g s (%g s), sigma %s, "
               "clipped variance %.1e, %s -> %s\n",
               g.n1, g.n2, g.d1, g.d2, g.nt, g.dt, static_cast<double>(g.nt) * g.dt, sigmas.c_str(),
               clipped, opt.format.c_str(), opt.out.c_str());
  return kExitOk;
}

}  // namespace windlog::cli
