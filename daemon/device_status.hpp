#pragma once
// The state of windlogd's link to the meter, one of four (docs/protocol.md section 6):
//   connected     the port is open and frames arrive (also just after it opened)
//   silent        the port is open but no valid frame came for device.silence_s
//   disconnected  no port is open: it closed (unplug, read error), an open failed, or the port
//                 cannot be resolved (looked up again every 5 s)
//   reconnecting  the port closed and the transport waits out its backoff between opens
// Ingest takes the first, second and fourth from the serial transport's states (the same names)
// and adds port lookups; the app records each change as a store event (none for reconnecting,
// which follows its disconnect), flags field frames while the state is not connected, logs it
// and announces it to clients and MQTT.
//
// It lives in the daemon because the port lookups are the daemon's. It is not a wire type either,
// so Ingest does not depend on the protocol library; the protocol carries the status as text, by
// the names device_status_name() gives (the hello's device.status, the device event, /api/status
// and the MQTT state).

#include <string_view>

namespace windlog::daemon {

enum class DeviceStatus { kConnected, kDisconnected, kSilent, kReconnecting };

// "connected", "disconnected", "silent" or "reconnecting": the names on the wire, in
// /api/status, in sd_notify's status line and in the log.
constexpr std::string_view device_status_name(DeviceStatus status) {
  switch (status) {
    case DeviceStatus::kConnected:
      return "connected";
    case DeviceStatus::kDisconnected:
      return "disconnected";
    case DeviceStatus::kSilent:
      return "silent";
    case DeviceStatus::kReconnecting:
      return "reconnecting";
  }
  return "unknown";
}

}  // namespace windlog::daemon
