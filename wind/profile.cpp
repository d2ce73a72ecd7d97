#include "wind/profile.hpp"

#include <array>
#include <cmath>
#include <limits>

namespace windlog::wind {
namespace {
constexpr std::array<TerrainPreset, 4> kPresets{{
    {"city", 0.7, 0.33},
    {"suburban", 0.3, 0.22},
    {"open", 0.03, 0.14},
    {"sea", 0.003, 0.10},
}};
}  // namespace

std::span<const TerrainPreset> terrain_presets() {
  return kPresets;
}

std::optional<TerrainPreset> terrain_by_name(std::string_view name) {
  for (const auto& p : kPresets)
    if (p.name == name) return p;
  return std::nullopt;
}

TerrainPreset terrain_nearest_roughness(double roughness_m) {
  const TerrainPreset* best = &kPresets[0];
  double best_d = std::numeric_limits<double>::infinity();
  for (const auto& p : kPresets) {
    const double d = std::abs(std::log(roughness_m) - std::log(p.roughness_m));
    if (d < best_d) {
      best_d = d;
      best = &p;
    }
  }
  return *best;
}

double power_law_speed(double speed_ref_ms, double z_ref_m, double z_m, double alpha) {
  return speed_ref_ms * std::pow(z_m / z_ref_m, alpha);
}

double power_law_exponent(double speed1_ms, double z1_m, double speed2_ms, double z2_m) {
  return std::log(speed2_ms / speed1_ms) / std::log(z2_m / z1_m);
}

double log_law_speed(double ustar_ms, double z_m, double roughness_m) {
  return ustar_ms / kVonKarman * std::log(z_m / roughness_m);
}

double friction_velocity(double mean_speed_ms, double z_m, double roughness_m) {
  return kVonKarman * mean_speed_ms / std::log(z_m / roughness_m);
}

double roughness_length(double mean_speed_ms, double ustar_ms, double z_m) {
  return z_m * std::exp(-kVonKarman * mean_speed_ms / ustar_ms);
}

double scale_to_height(double speed_ms, double sensor_height_m, double target_height_m,
                       double alpha) {
  return power_law_speed(speed_ms, sensor_height_m, target_height_m, alpha);
}

}  // namespace windlog::wind
