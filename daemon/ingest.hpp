#pragma once
// Ingest: the serial transport (drivers/serial) feeding the 1 Hz reducer (drivers/lutron), on
// the event loop. Emits samples and device status changes; resolves "--port auto" at every
// (re)open. Never fatal: a missing port is retried.
//
// With use_replay() the input is a replay (daemon/replay_source.hpp) instead: a capture's
// readings go through the same reducer, on the frames clock driven by the replay clock, and a
// CSV's samples are emitted as they are. The port is then "replay:FILE": "connected" while it
// plays, "disconnected" (detail "replay finished ...") at its end, as an unplugged meter.

#include "common/net.hpp"

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <functional>
#include <memory>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "daemon/device_status.hpp"
#include "daemon/ingest_options.hpp"
#include "daemon/replay_source.hpp"
#include "drivers/lutron/reducer.hpp"
#include "drivers/serial/transport.hpp"

namespace windlog::daemon {

struct IngestCounters {
  std::uint64_t samples = 0;
  std::uint64_t port_resolve_failures = 0;
};

class Ingest {
 public:
  using SampleSink = std::function<void(const lutron::Sample&)>;
  // status, the port path, and a detail text.
  using StatusSink = std::function<void(DeviceStatus, const std::string&, const std::string&)>;

  Ingest(boost::asio::io_context& io, IngestOptions options, SampleSink on_sample,
         StatusSink on_status);
  ~Ingest();

  // Before start(): read `data` instead of the port. hold: see ReplaySinks::hold; on_end:
  // called once the replay has been played and its last sample emitted.
  void use_replay(std::shared_ptr<const ReplayData> data, std::function<bool()> hold,
                  std::function<void()> on_end);

  void start();
  void stop();  // completes the open second (emitting it) and closes the port
  // SIGHUP: close and open again, possibly another port. A replay is not reopened: it goes on.
  void reopen(IngestOptions options);

  nlohmann::json counters_json() const;
  // ReplaySource::status_json(), or null when reading a port.
  nlohmann::json replay_json() const;

 private:
  void open_transport();
  void open_replay();
  void on_reading(const serial::TimedReading& r);
  void on_status(const serial::StatusEvent& e);
  void schedule_poll();
  void emit(const std::optional<lutron::Sample>& s);

  boost::asio::io_context& io_;
  IngestOptions options_;
  SampleSink on_sample_;
  StatusSink on_status_;
  std::unique_ptr<serial::SerialTransport> transport_;
  std::shared_ptr<const ReplayData> replay_data_;
  std::function<bool()> replay_hold_;
  std::function<void()> replay_end_;
  std::unique_ptr<ReplaySource> replay_;
  lutron::Reducer reducer_;
  boost::asio::steady_timer poll_timer_, retry_timer_;
  std::string port_path_;
  IngestCounters counters_;
  bool running_ = false;
};

}  // namespace windlog::daemon
