#pragma once
// The daemon's side of MQTT (docs/mqtt.md): turns samples, fits, events and the live model
// into the payloads of <prefix>/sample, /fit, /event and /state, plus Home Assistant's
// discovery configs, and hands them to a never-blocking mqtt::Publisher. Runs on the loop's
// thread; every call returns after a queue push. SQLite stays the record: nothing here can
// slow or refuse ingest.

#include <cstdint>
#include <deque>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "daemon/config.hpp"
#include "daemon/device_status.hpp"
#include "drivers/lutron/reducer.hpp"
#include "mqtt/publisher.hpp"
#include "wind/fit.hpp"

namespace windlog::daemon {

class MqttBridge {
 public:
  // The recording this station publishes: its session on the daemon's own store.
  struct Run {
    std::int64_t session_id = 0;
    std::int64_t started_ms = 0;
  };

  // Starts the publisher (which connects in the background) and retains status, discovery and
  // a first state. Fails only when the client cannot be made from the options.
  static Expected<std::unique_ptr<MqttBridge>, std::string> start(const Config& config, Run run);

  void on_sample(const lutron::Sample& s);
  // A fit as stored (fit_id unset if the store refused it); live: whether it became the model.
  void on_fit(const wind::FitResult& fit, std::optional<std::int64_t> fit_id,
              std::int64_t window_start_ms, std::int64_t window_end_ms, bool live);
  // A store event at t_ms (Unix ms, the stored row's time).
  void on_event(std::int64_t t_ms, std::string_view kind, const nlohmann::json& details);
  void on_device(DeviceStatus status);

  // /api/status's "mqtt" object.
  nlohmann::json status_json() const;
  void stop();  // drains for up to 1 s, then "offline" and a clean disconnect

 private:
  MqttBridge(const Config& config, Run run, std::unique_ptr<mqtt::Publisher> publisher);
  nlohmann::json state_json() const;
  void publish_state();
  void publish_record(const char* level, const nlohmann::json& payload, bool retain);

  const Config& config_;
  Run run_;
  std::unique_ptr<mqtt::Publisher> publisher_;
  std::deque<double> last_3s_ms_;  // the gust: the largest of the last 3 one-second samples
  std::optional<lutron::Sample> last_sample_;
  std::uint64_t samples_ = 0;
  DeviceStatus device_ = DeviceStatus::kDisconnected;
  // The live model's window statistics and when it was swapped in (steady clock).
  std::optional<wind::WindowStats> model_stats_;
  std::optional<std::int64_t> model_fit_id_;
  std::chrono::steady_clock::time_point model_at_{};
};

}  // namespace windlog::daemon
