// windlog ports: the serial ports libserialport sees, and which one --port auto would take.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "drivers/discovery/ports.hpp"

namespace windlog::cli {
namespace {

nlohmann::ordered_json port_json(const discovery::PortInfo& p) {
  nlohmann::ordered_json j;
  j["path"] = p.path;
  j["by_id"] = p.by_id.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(p.by_id);
  j["description"] = p.description;
  j["usb"] = p.usb;
  j["vid_pid"] =
      p.usb_id ? nlohmann::ordered_json(p.usb_id->str()) : nlohmann::ordered_json(nullptr);
  j["serial"] = p.serial;
  j["manufacturer"] = p.manufacturer;
  j["product"] = p.product;
  return j;
}

}  // namespace

int run_ports(const PortsOptions& opt) {
  auto ports = discovery::list_ports();
  if (!ports) {
    std::fprintf(stderr, "windlog ports: %s\n", ports.error().message.c_str());
    return kExitFailure;
  }
  auto chosen = discovery::select_auto_port(*ports, discovery::default_meter_adapters());
  if (opt.json) {
    nlohmann::ordered_json arr = nlohmann::ordered_json::array();
    for (const auto& p : *ports) {
      auto j = port_json(p);
      j["auto"] = chosen && chosen->path == p.path;
      arr.push_back(j);
    }
    std::printf("%s\n", arr.dump().c_str());
    return kExitOk;
  }
  if (ports->empty()) std::printf("no serial ports\n");
  for (const auto& p : *ports) {
    const bool is_auto = chosen && chosen->path == p.path;
    std::printf("%s %s\n", is_auto ? "*" : " ", p.path.c_str());
    if (!p.by_id.empty()) std::printf("    by-id:        %s\n", p.by_id.c_str());
    if (!p.description.empty()) std::printf("    description:  %s\n", p.description.c_str());
    if (p.usb_id) std::printf("    usb:          %s\n", p.usb_id->str().c_str());
    if (!p.manufacturer.empty()) std::printf("    manufacturer: %s\n", p.manufacturer.c_str());
    if (!p.product.empty()) std::printf("    product:      %s\n", p.product.c_str());
    if (!p.serial.empty()) std::printf("    serial:       %s\n", p.serial.c_str());
  }
  if (chosen) {
    std::printf("--port auto: %s\n", discovery::stable_path(*chosen).c_str());
  } else {
    std::printf("%s\n", chosen.error().message.c_str());
  }
  return kExitOk;
}

}  // namespace windlog::cli
