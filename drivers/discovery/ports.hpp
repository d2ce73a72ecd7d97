#pragma once
// Serial port discovery: what `windlog ports` lists and how `--port auto` chooses.
//
// --port auto (select_auto_port), in order:
//   1. the USB ports whose VID:PID is in the preferred list (default: the common USB-serial
//      chips, default_meter_adapters()): exactly one -> it; several -> kAmbiguous;
//   2. else every USB serial port: exactly one -> it; several -> kAmbiguous;
//   3. else kNoPort.
// The chosen port is opened by its /dev/serial/by-id path when it has one (stable across
// re-plugging and renumbering), else by its device path (stable_path()).

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/expected.hpp"

namespace windlog::discovery {

struct VidPid {
  std::uint16_t vid = 0;
  std::uint16_t pid = 0;
  bool operator==(const VidPid&) const = default;
  std::string str() const;  // "0403:6001", lower-case hex
};
std::optional<VidPid> parse_vid_pid(std::string_view text);  // "0403:6001" (hex, either case)
// Parses a comma-separated list ("0403:6001,10c4:ea60"); nullopt if any item is malformed.
std::optional<std::vector<VidPid>> parse_vid_pid_list(std::string_view text);

// FTDI 0403:6001, Prolific 067b:2303, WCH CH340 1a86:7523, Silicon Labs CP210x 10c4:ea60.
std::span<const VidPid> default_meter_adapters();

struct PortInfo {
  std::string path;         // e.g. /dev/ttyUSB0
  std::string by_id;        // /dev/serial/by-id/... pointing at path; empty if none
  std::string description;  // libserialport's description
  bool usb = false;
  std::optional<VidPid> usb_id;
  std::string serial;        // USB serial number; empty if unknown
  std::string manufacturer;  // USB manufacturer; empty if unknown
  std::string product;       // USB product; empty if unknown
};

// by_id if set, else path.
const std::string& stable_path(const PortInfo& port);
// One line naming a port for messages: "/dev/ttyUSB0 (0403:6001 FTDI FT232R, serial A1B2)".
std::string describe_port(const PortInfo& port);

enum class DiscoveryErrc {
  kEnumerate,  // libserialport could not list ports
  kNoPort,     // no candidate
  kAmbiguous,  // several candidates; `candidates` lists them
};

struct DiscoveryError {
  DiscoveryErrc code = DiscoveryErrc::kNoPort;
  std::string message;  // complete, for the user; names every candidate when ambiguous
  std::vector<PortInfo> candidates;
};

// Enumerates the system's serial ports, resolving by-id links found in by_id_dir.
Expected<std::vector<PortInfo>, DiscoveryError> list_ports(
    const std::string& by_id_dir = "/dev/serial/by-id");

// Pure: the policy above, over a given list.
Expected<PortInfo, DiscoveryError> select_auto_port(std::span<const PortInfo> ports,
                                                    std::span<const VidPid> preferred);

// "auto" -> list_ports + select_auto_port + stable_path; anything else is returned unchanged.
Expected<std::string, DiscoveryError> resolve_port(const std::string& spec,
                                                   std::span<const VidPid> preferred);

}  // namespace windlog::discovery
