#pragma once
// K WebSocket subscribers of windlogd on one io_context (one thread), for one measured phase of
// the load test. This header is Beast-free; ws_clients.cpp is the only file that includes Beast.
//
// A phase: all clients connect, send one subscribe (docs/protocol.md section 3) and read frames.
// Only what arrives inside the measurement window [warmup_s, warmup_s + measure_s) from the
// start of the phase is counted. The phase ends by itself at the window's end: every socket is
// closed and run_phase returns, whatever the server does (connect and handshake time out).

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace windlog::loadgen {

struct Target {
  std::string address = "127.0.0.1";  // a numeric IPv4/IPv6 address (loopback in practice)
  std::uint16_t port = 8765;
  std::string path = "/v1/stream";
};

struct Subscription {
  int nx = 64, ny = 64;
  double dx_m = 0.25, dy_m = 0.25;
  double rate_hz = 60;
  bool u = true, v = true;
  bool f16 = false;  // "encoding": "f16" instead of the default f32
};

// Client 0 of a phase stops reading at stop_after_s (from the phase start) for stop_for_s, with a
// small kernel receive buffer so that the server's backpressure starts quickly.
struct SlowReader {
  double stop_after_s = 2;
  double stop_for_s = 5;
  int receive_buffer_bytes = 64 * 1024;
};

struct PhaseOptions {
  Target target;
  Subscription subscription;
  int clients = 1;
  double warmup_s = 2;
  double measure_s = 10;
  double connect_timeout_s = 5;
  std::optional<SlowReader> slow;  // applies to client 0
};

struct ClientResult {
  bool slow = false;
  bool subscribed = false;             // got "subscribed" with the expected frame size
  std::string error;                   // the first problem seen, empty if none
  std::uint64_t frames = 0;            // frames received inside the window
  std::uint64_t frames_total = 0;      // over the whole phase
  std::uint64_t bad_frames = 0;        // binary messages that are not valid frames of this grid
  std::uint64_t seq_gap_frames = 0;    // frames missing between consecutive seq inside the window
  std::uint64_t dropped_reported = 0;  // sum of "dropped" events received inside the window
  std::uint64_t seq_gap_frames_total = 0, dropped_reported_total = 0;  // over the whole phase
  std::vector<std::int32_t> latency_us;  // receipt time - server_time_us, per frame in window
};

// Called on the io thread at the window's start and end (to sample the daemon's CPU there).
struct WindowHooks {
  std::function<void()> on_start;
  std::function<void()> on_end;
};

std::vector<ClientResult> run_phase(const PhaseOptions& options, const WindowHooks& hooks);

}  // namespace windlog::loadgen
