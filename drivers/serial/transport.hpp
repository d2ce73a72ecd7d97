#pragma once
// The meter's serial transport: opens a tty at 9600 8N1 with DTR asserted, reads it
// asynchronously in the caller's io_context, parses Lutron frames and hands each reading to a
// sink. It knows nothing of storage or sockets.
//
// Never fatal: an open failure, EOF or read error closes the port and retries the SAME path
// with backoff (reconnect_initial, doubling to reconnect_max; reset once a valid frame arrives),
// so a /dev/serial/by-id/... path survives unplugging. The link is in one of four states, and
// each change goes to the status sink (docs/meter.md, "Serial transport"):
//   kConnected     the port opened (detail: the path), or the first valid frame after kSilent
//                  arrived (detail: "frames resumed")
//   kDisconnected  the port closed (detail: the reason), or the first open of an outage failed
//                  (detail: the error); always followed at once by kReconnecting
//   kReconnecting  closed, waiting out the backoff between open attempts (detail: the next
//                  delay); reported once per outage, however many opens fail
//   kSilent        open, but no valid frame for silence_timeout (reported once per silence)
// Threading: every callback runs on the io_context's thread(s) running io.run(); all calls must
// come from that thread. After stop() (or destruction) no callback is made.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "drivers/lutron/counters.hpp"
#include "drivers/lutron/decoder.hpp"

namespace boost::asio {
class io_context;
}

namespace windlog::serial {

struct TransportOptions {
  std::string path;  // e.g. /dev/serial/by-id/usb-FTDI_...; resolved anew at every open
  unsigned baud = 9600;
  std::chrono::milliseconds reconnect_initial{500};
  std::chrono::milliseconds reconnect_max{5000};
  std::chrono::milliseconds silence_timeout{5000};
  std::size_t read_chunk_bytes = 256;
};

enum class StatusKind { kConnected, kDisconnected, kSilent, kReconnecting };
// "connected", "disconnected", "silent", "reconnecting": the daemon's names too.
std::string_view status_name(StatusKind kind);

struct StatusEvent {
  StatusKind kind = StatusKind::kConnected;
  std::int64_t t_ms = 0;  // host epoch ms
  std::string detail;
};

struct TimedReading {
  std::int64_t t_ms = 0;  // host epoch ms at which the chunk completing the frame was read
  lutron::Reading reading;
};

struct TransportCounters {
  std::uint64_t connects = 0;
  std::uint64_t disconnects = 0;
  std::uint64_t open_failures = 0;
  std::uint64_t bytes_read = 0;
};

// Epoch milliseconds; the default reads std::chrono::system_clock.
using EpochClock = std::function<std::int64_t()>;

class SerialTransport {
 public:
  // counters: the frame counters so far (cumulative over reconnects), for sinks that log them.
  using ReadingSink = std::function<void(const TimedReading&, const lutron::FrameCounters&)>;
  using StatusSink = std::function<void(const StatusEvent&)>;

  SerialTransport(boost::asio::io_context& io, TransportOptions options, ReadingSink on_reading,
                  StatusSink on_status, EpochClock clock = {});
  ~SerialTransport();  // stop()
  SerialTransport(const SerialTransport&) = delete;
  SerialTransport& operator=(const SerialTransport&) = delete;

  void start();  // first open attempt is posted to the io_context; returns at once
  void stop();   // closes the port, cancels timers; idempotent

  bool connected() const;
  lutron::FrameCounters frame_counters() const;
  TransportCounters counters() const;
  const TransportOptions& options() const;

 private:
  class Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace windlog::serial
