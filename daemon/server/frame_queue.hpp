#pragma once
// A subscriber's bounded frame queue (docs/protocol.md section 7): at most `capacity` frames;
// pushing into a full queue drops the OLDEST frame. A fixed ring, so queueing a frame never
// allocates (a std::deque allocates a node every few dozen frames per client).

#include <cstddef>
#include <vector>

#include "daemon/server/subscriber.hpp"

namespace windlog::daemon::server {

class FrameQueue {
 public:
  explicit FrameQueue(std::size_t capacity) : slots_(capacity < 1 ? 1 : capacity) {}

  // Appends; returns true when the oldest frame had to be dropped to make room.
  bool push(SharedFrame frame) {
    bool dropped = false;
    if (count_ == slots_.size()) {
      slots_[head_].reset();
      head_ = (head_ + 1) % slots_.size();
      --count_;
      dropped = true;
    }
    slots_[(head_ + count_) % slots_.size()] = std::move(frame);
    ++count_;
    return dropped;
  }

  // The oldest frame, removed; null when empty.
  SharedFrame pop() {
    if (count_ == 0) return nullptr;
    SharedFrame f = std::move(slots_[head_]);
    head_ = (head_ + 1) % slots_.size();
    --count_;
    return f;
  }

  void clear() {
    while (count_ > 0) pop();
  }

  bool empty() const { return count_ == 0; }
  std::size_t size() const { return count_; }
  std::size_t capacity() const { return slots_.size(); }

 private:
  std::vector<SharedFrame> slots_;
  std::size_t head_ = 0, count_ = 0;
};

}  // namespace windlog::daemon::server
