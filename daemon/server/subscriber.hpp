#pragma once
// What the stream hub sends to, and what produces frames. No Beast: the WebSocket session
// implements Subscriber, the live field implements FrameSource; tests implement both.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "protocol/client_message.hpp"

namespace windlog::daemon::server {

// Encoded once per subscription group and tick, shared read-only by every member's queue.
using SharedFrame = std::shared_ptr<const std::vector<std::byte>>;
using SharedText = std::shared_ptr<const std::string>;

// Implementations must not call back into the hub from these (the hub is iterating); defer
// any reaction (closing, unsubscribing) by posting it to the loop.
class Subscriber {
 public:
  virtual ~Subscriber() = default;
  // Queue a frame; a full queue drops its oldest frame (the subscriber counts it). Never blocks.
  virtual void deliver_frame(const SharedFrame& frame) = 0;
  // Queue a JSON message; never dropped.
  virtual void deliver_text(const SharedText& text) = 0;
};

// The subscription fields that decide a frame's content: subscribers that agree on all of them
// share one encoded frame per tick.
struct GroupKey {
  protocol::Grid grid;
  double rate_hz = 0;
  double height_m = 0;
  std::uint8_t components = 0;  // protocol::kComponentU | kComponentV
  protocol::FrameEncoding encoding = protocol::FrameEncoding::kF32;
  // clang-tidy 14 takes the literal 0 that a defaulted <=> compares against for a null pointer.
  auto operator<=>(const GroupKey&) const = default;  // NOLINT(modernize-use-nullptr)
};

GroupKey group_key(const protocol::Subscription& sub);

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The current time on the field clock, seconds (monotonic).
  virtual double field_time_s() const = 0;
  // Encode the frame of `key` at field time t_s with sequence number seq. Never null on success;
  // nullptr if the field cannot produce it (logged by the source; the tick is skipped).
  virtual SharedFrame render(const GroupKey& key, std::uint64_t seq, double t_s) = 0;
};

}  // namespace windlog::daemon::server
