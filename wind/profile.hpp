#pragma once
// Mean-wind profile near the ground (paper Section 2.2): the power law (Eq. 1), the logarithmic
// law (Eq. 2) and the terrain presets of Table 2. Pure functions; heights in metres, speeds in m/s.

#include <optional>
#include <span>
#include <string_view>

namespace windlog::wind {

inline constexpr double kVonKarman = 0.4;  // k in Eq. 2

// Table 2: typical roughness length z0 and power-law exponent alpha for a terrain.
struct TerrainPreset {
  std::string_view name;  // "city", "suburban", "open", "sea"
  double roughness_m;
  double alpha;
};

// The four Table 2 presets, in the paper's order (city, suburban, open, sea).
std::span<const TerrainPreset> terrain_presets();
// Case-sensitive lookup by name; nullopt for an unknown name.
std::optional<TerrainPreset> terrain_by_name(std::string_view name);
// The preset whose roughness length is nearest (in log z0) to roughness_m; used to pick the
// power-law exponent when only z0 is configured.
TerrainPreset terrain_nearest_roughness(double roughness_m);

// Eq. 1: U(z) = U(z_ref) (z / z_ref)^alpha. Requires z_m > 0 and z_ref_m > 0.
double power_law_speed(double speed_ref_ms, double z_ref_m, double z_m, double alpha);
// Eq. 1 solved for alpha from two speeds at two heights. Requires positive speeds, z1 != z2.
double power_law_exponent(double speed1_ms, double z1_m, double speed2_ms, double z2_m);

// Eq. 2: U(z) = (u*/k) ln(z/z0). Requires z_m > roughness_m > 0.
double log_law_speed(double ustar_ms, double z_m, double roughness_m);
// Eq. 2 solved for u*: u* = k U / ln(z/z0). Requires z_m > roughness_m > 0.
double friction_velocity(double mean_speed_ms, double z_m, double roughness_m);
// Eq. 2 solved for z0 from a speed and u*: z0 = z exp(-k U / u*). Requires ustar_ms > 0.
double roughness_length(double mean_speed_ms, double ustar_ms, double z_m);

// Scale a speed measured at sensor height to another height with the power law (Eq. 1), as the
// paper does for grass below a 3 m sensor (Section 4.2). Heights must be > 0.
double scale_to_height(double speed_ms, double sensor_height_m, double target_height_m,
                       double alpha);

}  // namespace windlog::wind
