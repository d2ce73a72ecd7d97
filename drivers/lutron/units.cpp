#include "drivers/lutron/units.hpp"

#include <array>

namespace windlog::lutron {
namespace {

// Display ranges follow the AM-4204 data sheet (0.2-20.0 m/s and its equivalents, 0-50 degC);
// the simulator clamps to [0, max_display] for speeds (see docs/meter.md).
constexpr double kKnotToMs = 1852.0 / 3600.0;
constexpr double kKmhToMs = 1.0 / 3.6;
constexpr double kFtMinToMs = 0.00508;
constexpr double kMphToMs = 0.44704;
constexpr double kFahrenheitScale = 5.0 / 9.0;

constexpr std::array<UnitInfo, 9> kUnits{{
    {"08", "m/s", Quantity::kSpeed, 2, 20.0, 1.0, 0.0},
    {"09", "knots", Quantity::kSpeed, 1, 38.8, kKnotToMs, 0.0},
    {"10", "km/h", Quantity::kSpeed, 1, 72.0, kKmhToMs, 0.0},
    {"11", "ft/min", Quantity::kSpeed, 0, 3937.0, kFtMinToMs, 0.0},
    {"12", "mph", Quantity::kSpeed, 1, 44.7, kMphToMs, 0.0},
    {"01", "degC", Quantity::kTemperature, 1, 100.0, 1.0, 0.0},
    {"02", "degF", Quantity::kTemperature, 1, 212.0, kFahrenheitScale, 32.0},
    {"84", "CMM", Quantity::kFlow, 1, 9999.0, 1.0, 0.0},
    {"85", "CFM", Quantity::kFlow, 1, 9999.0, 1.0, 0.0},
}};

}  // namespace

std::string_view quantity_name(Quantity q) {
  switch (q) {
    case Quantity::kSpeed:
      return "speed";
    case Quantity::kTemperature:
      return "temperature";
    case Quantity::kFlow:
      return "flow";
  }
  return "unknown";
}

std::span<const UnitInfo> unit_table() {
  return kUnits;
}

std::optional<UnitInfo> unit_by_code(std::string_view code) {
  for (const auto& u : kUnits) {
    if (u.code == code) return u;
  }
  return std::nullopt;
}

std::optional<UnitInfo> unit_by_name(std::string_view name) {
  if (name == "mile/h") name = "mph";
  for (const auto& u : kUnits) {
    if (u.name == name) return u;
  }
  return std::nullopt;
}

}  // namespace windlog::lutron
