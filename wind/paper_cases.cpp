#include "wind/paper_cases.hpp"

#include <array>

#include "wind/profile.hpp"

namespace windlog::wind {
namespace {
constexpr std::array<PaperCase, 3> kCases{{
    {"case1", "suburban", 3.0, 0.3, 3.81, 6.7, 1.1, 0.66, 0.28, {83762, 20941, 1.78, 1.57, 2.1}},
    {"case2", "city", 3.0, 0.7, 2.2, 6.0, 1.03, 0.6, 0.46, {8283, 2071, 1.70, 1.62, 2.1}},
    {"case3", "city", 3.0, 0.7, 1.16, 3.5, 0.68, 0.31, 0.79, {5314, 1329, 1.77, 1.56, 2.1}},
}};
}  // namespace

std::span<const PaperCase> paper_cases() {
  return kCases;
}

std::optional<PaperCase> paper_case_by_name(std::string_view name) {
  for (const auto& c : kCases)
    if (c.name == name) return c;
  return std::nullopt;
}

SpectrumModel paper_case_model(const PaperCase& c, ModelKind kind) {
  SpectrumModel m;
  m.kind = kind;
  m.olesen = c.olesen;
  m.height_m = c.height_m;
  m.mean_speed_ms = c.mean_speed_ms;
  m.ustar_ms = friction_velocity(c.mean_speed_ms, c.height_m, c.roughness_m);
  return m;
}

}  // namespace windlog::wind
