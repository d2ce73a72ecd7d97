#pragma once
// windlogd's wiring on one Boost.Asio event loop:
//   ingest -> store (flushed every store.flush_interval_s) + in-memory ring + live field low band
//   every model.refit_every samples -> Refitter (worker) -> posted back -> store, cross-fade
//   device status -> store events + client events
//   samples, fits, events, state -> MQTT publisher (its own thread, bounded queue), if enabled
//   server (HTTP, JSON API, WebSocket hub) <- live field frames
//   signals: SIGTERM/SIGINT flush, close the session and leave the loop (exit 0); SIGHUP reloads
//   sd_notify: READY=1 once the store is open and the port listens, WATCHDOG=1, STATUS=.
//   --replay: ingest reads a loaded ReplayData instead of the port (app_replay.cpp); the
//   session spans the replayed samples, and with --exit-at-end the end shuts down as SIGTERM.

#include "common/net.hpp"

#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <deque>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>

#include "daemon/api.hpp"
#include "daemon/config.hpp"
#include "daemon/device_status.hpp"
#include "daemon/ingest.hpp"
#include "daemon/live_field.hpp"
#include "daemon/live_model.hpp"
#include "daemon/mqtt_bridge.hpp"
#include "daemon/refit.hpp"
#include "daemon/server/server.hpp"
#include "store/store.hpp"

namespace windlog::daemon {

class App : public server::ServerHooks {
 public:
  // replay: the --replay file, loaded and checked (load_replay); null to read device.port.
  App(boost::asio::io_context& io, Invocation invocation, std::string default_web_root,
      std::shared_ptr<const ReplayData> replay = {});
  ~App() override;

  // Opens the store and session, starts the field, the server and ingest, then READY=1.
  // An error here is fatal (the caller exits 1): bad database, port in use.
  Expected<void, std::string> start();

  std::string hello_json() override;
  server::HttpResponse api_get(std::string_view path,
                               const std::map<std::string, std::string>& query) override;

 private:
  void on_sample(const lutron::Sample& s);
  void on_device(DeviceStatus status, const std::string& port, const std::string& detail);
  void attach_replay();  // app_replay.cpp
  void on_replay_end();
  void maybe_refit();
  void on_refit(RefitOutcome outcome);
  // A refit that leaves the live model in place: counted in counter, logged, recorded as a
  // refit_failed event (details plus the reason) and sent to clients as fit_failed.
  void refit_failed(std::uint64_t& counter, const std::string& reason, nlohmann::json details,
                    int window_samples, const std::string& log_message);
  void record_event(store::EventKind kind, const nlohmann::json& details);
  void schedule_flush();
  void flush_store();
  void schedule_status();
  void wait_signals();
  void reload();
  void shutdown();
  void wait_for_sessions();
  StationSnapshot snapshot() const;

  boost::asio::io_context& io_;
  Invocation invocation_;
  std::string default_web_root_;
  std::shared_ptr<const ReplayData> replay_;
  Config config_;
  std::optional<store::Store> store_;
  store::SessionId session_ = 0;
  std::int64_t session_started_ms_ = 0;
  std::unique_ptr<StoreApi> store_api_;
  LiveModel model_;
  std::unique_ptr<LiveField> field_;
  std::unique_ptr<server::Server> server_;
  std::unique_ptr<Ingest> ingest_;
  std::unique_ptr<Refitter> refitter_;
  std::unique_ptr<MqttBridge> mqtt_;  // null unless mqtt.url is set and the client was made
  std::string mqtt_error_;            // why it could not be made
  boost::asio::signal_set signals_;
  boost::asio::steady_timer flush_timer_, status_timer_, exit_timer_;
  std::optional<std::chrono::microseconds> watchdog_;
  std::chrono::steady_clock::time_point exit_deadline_{};

  std::deque<double> ring_speed_;  // the last model.window samples
  std::deque<std::int64_t> ring_t_ms_;
  std::size_t since_refit_ = 0;
  std::optional<wind::FitResult> last_fit_;
  std::chrono::steady_clock::time_point last_fit_at_{};
  std::chrono::steady_clock::time_point started_at_{};
  std::int64_t last_sample_ms_ = 0;
  DeviceStatus device_status_ = DeviceStatus::kDisconnected;
  std::string device_port_;
  AppCounters counters_;
  bool flush_failing_ = false;
  // The details of a store_error event that could not be written (the disk was full too), to
  // be recorded once a flush succeeds again; empty: none.
  std::string unrecorded_store_error_;
  bool stopping_ = false;
};

}  // namespace windlog::daemon
