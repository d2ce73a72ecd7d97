#pragma once
// Plays a ReplayData (daemon/replay_file.hpp) on the event loop, in place of the serial
// transport: a capture's bytes go through the same lexer and decoder (lutron::FrameParser),
// and each reading goes to on_reading stamped by the replay clock (speed reading k at
// start_ms + 1000 k, any other reading at the time of the speed reading before it); a CSV's
// rows go to on_sample as they are.
//
// Pacing: an item stamped t is delivered (t - t_prev) / speed wall-clock seconds after the one
// stamped t_prev (anchored, so there is no drift); speed 0 delivers as fast as possible, a batch
// at a time so the loop keeps serving. Before each item, while hold() is true (the daemon is
// still fitting a window), the replay waits and the pacing restarts from the release: every
// window the live daemon would fit is fitted, whatever the speed.
//
// After the last item on_drained() runs (the owner completes its open second there), then the
// replay waits for hold() once more and calls on_end(). Callbacks run on the loop's thread;
// none after stop() or destruction.

#include "common/net.hpp"

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>

#include <nlohmann/json_fwd.hpp>

#include "daemon/replay_file.hpp"
#include "drivers/lutron/parser.hpp"
#include "drivers/lutron/reducer.hpp"

namespace windlog::daemon {

struct ReplaySinks {
  std::function<void(const lutron::Reading&, std::int64_t t_ms)> on_reading;  // capture
  std::function<void(const lutron::Sample&)> on_sample;                       // CSV
  std::function<bool()> hold;  // optional: true while the next item must wait
  std::function<void()> on_drained;
  std::function<void()> on_end;
};

class ReplaySource {
 public:
  ReplaySource(boost::asio::io_context& io, std::shared_ptr<const ReplayData> data, double speed,
               ReplaySinks sinks);
  ~ReplaySource();
  ReplaySource(const ReplaySource&) = delete;
  ReplaySource& operator=(const ReplaySource&) = delete;

  void start();  // the first item is posted; returns at once
  void stop();   // idempotent

  const ReplayData& data() const { return *data_; }
  bool done() const { return done_; }
  std::uint64_t position() const { return position_; }  // bytes fed, or rows taken
  lutron::FrameCounters frame_counters() const { return parser_.counters(); }
  // {"file", "format", "speed", "position", "total", "items", "replay_t_ms", "done"}
  nlohmann::json status_json() const;

 private:
  struct Item {
    std::int64_t t_ms = 0;
    std::optional<lutron::Reading> reading;  // capture
    std::optional<lutron::Sample> sample;    // CSV
  };
  using Clock = std::chrono::steady_clock;

  void step();
  bool fetch();  // fills pending_ with the next item; false at the end of the data
  void deliver(const Item& item);
  void finish();
  void wait_then(std::chrono::steady_clock::duration d, void (ReplaySource::*next)());
  void end_when_released();

  boost::asio::io_context& io_;
  std::shared_ptr<const ReplayData> data_;
  double speed_;
  ReplaySinks sinks_;
  boost::asio::steady_timer timer_;
  std::shared_ptr<bool> alive_;
  lutron::FrameParser parser_;
  std::uint64_t position_ = 0;  // bytes fed (capture) or rows taken (CSV)
  std::uint64_t items_ = 0;     // readings or rows delivered
  std::uint64_t speed_readings_ = 0;
  std::int64_t replay_t_ms_ = 0;  // the stamp of the last item delivered
  std::optional<Item> pending_;
  // Pacing anchor: the wall-clock time at which the item stamped anchor_t_ms_ was due.
  std::optional<Clock::time_point> anchor_wall_;
  std::int64_t anchor_t_ms_ = 0;
  bool held_ = false;
  bool started_ = false, stopped_ = false, done_ = false;
};

}  // namespace windlog::daemon
