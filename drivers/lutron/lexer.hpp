#pragma once
// Byte stream -> 16-byte Lutron frames. Pure and incremental: feed it chunks of any size, split
// anywhere; it keeps at most one partial candidate between calls and never trusts read
// boundaries.
//
// Policy (docs/meter.md, "Lexer and decoder outcomes"):
//   - Outside a candidate, every byte that is not STX is garbage (counted, dropped).
//   - An STX opens a candidate. The candidate ends as
//       kOk         16 bytes with D14 == '4' and D0 == CR (content is checked by the decoder);
//       kBadLength  a frame of the wrong length: another STX or a CR arrives before byte 16
//                   (cut short), or D14 was right and a CR arrives within kMaxOverlong bytes
//                   after a wrong D0 (too long); also an incomplete candidate at finish();
//       kBadFraming D14 != '4' at byte 16, or D0 != CR with no CR before the next STX or
//                   within kMaxOverlong bytes (a bad terminator).
//   Any STX after a candidate's first byte ends that candidate and opens the next one, so a
//   real frame start is never skipped.
//
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "drivers/lutron/frame.hpp"

namespace windlog::lutron {

struct LexEvent {
  FrameOutcome outcome;  // kOk, kBadLength or kBadFraming
  RawFrame frame{};      // the frame when outcome == kOk
  // Bytes consumed by this candidate: 16 for kOk; 16..kMaxOverlong for kBadFraming (over-long
  // ones); 1..15 or 17..kMaxOverlong for kBadLength.
  std::size_t length = 0;
};

// How far past byte 16 an over-long candidate is followed, looking for its CR.
inline constexpr std::size_t kMaxOverlong = 2 * kFrameSize;

class Lexer {
 public:
  // Calls on_event(const LexEvent&) for every finished candidate, in stream order.
  template <class OnEvent>
  void feed(std::span<const std::uint8_t> bytes, OnEvent&& on_event) {
    for (std::uint8_t b : bytes) {
      if (auto ev = push(b)) on_event(*ev);
    }
  }
  // End of stream (EOF, disconnect): an incomplete candidate is reported as kBadLength (an
  // over-long one as kBadFraming) and the lexer starts hunting afresh. Returns false if
  // nothing was pending.
  template <class OnEvent>
  bool finish(OnEvent&& on_event) {
    if (buf_.empty()) return false;
    on_event(finish_candidate(buf_.size() < kFrameSize ? FrameOutcome::kBadLength
                                                       : FrameOutcome::kBadFraming));
    return true;
  }

  std::uint64_t garbage_bytes() const { return garbage_bytes_; }
  std::size_t pending_bytes() const { return buf_.size(); }

 private:
  std::optional<LexEvent> push(std::uint8_t b);
  LexEvent finish_candidate(FrameOutcome outcome);  // reports and clears the open candidate

  std::vector<std::uint8_t> buf_;  // the open candidate, buf_[0] == STX when non-empty
  std::uint64_t garbage_bytes_ = 0;
};

}  // namespace windlog::lutron
