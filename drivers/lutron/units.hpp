#pragma once
// The unit table of the AM-42xx anemometer family: the ONE place that maps the two-character
// annunciator code (D12 D11) to a unit, a quantity and a conversion to SI. The codes come from an
// open-source AM-42xx parser and are not confirmed by an AM-4204 manual: correct them here.

#include <optional>
#include <span>
#include <string_view>

namespace windlog::lutron {

enum class Quantity {
  kSpeed,        // SI value in m/s
  kTemperature,  // SI value in degC
  kFlow,         // air flow (CMM/CFM): kept in its own unit, never a wind speed
};
std::string_view quantity_name(Quantity q);  // "speed", "temperature", "flow"

struct UnitInfo {
  std::string_view code;  // the two wire characters, e.g. "08"
  std::string_view name;  // display name, e.g. "m/s", "km/h", "degC", "CMM"
  Quantity quantity;
  int default_decimals;  // decimals am4204-sim shows for this unit
  double max_display;    // top of the simulated display range, in this unit
  // si = (value - offset) * scale. For flow, scale = 1 and offset = 0 (no SI conversion).
  double scale;
  double offset;

  double to_si(double value) const { return (value - offset) * scale; }
  double from_si(double si) const { return si / scale + offset; }
};

std::span<const UnitInfo> unit_table();
// Lookup by wire code ("08"); nullopt for an unknown code.
std::optional<UnitInfo> unit_by_code(std::string_view code);
// Lookup by name ("m/s", "km/h", "knots", "ft/min", "mph", "degC", "degF", "CMM", "CFM").
// "mile/h" is accepted as an alias of "mph".
std::optional<UnitInfo> unit_by_name(std::string_view name);

}  // namespace windlog::lutron
