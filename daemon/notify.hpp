#pragma once
// systemd notification (sd_notify): READY=1 once the store is open and the port listens,
// WATCHDOG=1 from the event loop, STATUS= lines, STOPPING=1 and RELOADING=1. Every call is a
// no-op outside systemd (no NOTIFY_SOCKET), so the daemon runs the same by hand and in tests.

#include <chrono>
#include <optional>
#include <string_view>

namespace windlog::daemon::notify {

void ready();
void reloading();
void stopping();
void watchdog();
void status(std::string_view text);

// The watchdog interval systemd expects pings within (WatchdogSec=), or nullopt when disabled.
// Ping at half of it.
std::optional<std::chrono::microseconds> watchdog_interval();

}  // namespace windlog::daemon::notify
