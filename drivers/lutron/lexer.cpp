#include "drivers/lutron/lexer.hpp"

#include <algorithm>

namespace windlog::lutron {

std::optional<LexEvent> Lexer::push(std::uint8_t b) {
  if (buf_.empty()) {
    if (b == kStx) {
      buf_.push_back(b);
    } else {
      ++garbage_bytes_;
    }
    return std::nullopt;
  }
  if (b == kStx) {
    // A new frame start ends the open candidate: cut short (< 16 bytes), or an over-long one
    // whose CR never came. Keep the STX as the next candidate.
    LexEvent ev{buf_.size() < kFrameSize ? FrameOutcome::kBadLength : FrameOutcome::kBadFraming,
                {},
                buf_.size()};
    buf_.clear();
    buf_.push_back(b);
    return ev;
  }
  buf_.push_back(b);
  if (buf_.size() > kFrameSize) {
    // Over-long candidate (D14 was right, D0 was not CR): a CR soon after means a frame of the
    // wrong length; no CR within kMaxOverlong bytes means a bad terminator.
    if (b == kCr) return finish_candidate(FrameOutcome::kBadLength);
    if (buf_.size() == kMaxOverlong) return finish_candidate(FrameOutcome::kBadFraming);
    return std::nullopt;
  }
  if (b == kCr && buf_.size() < kFrameSize) return finish_candidate(FrameOutcome::kBadLength);
  if (buf_.size() < kFrameSize) return std::nullopt;
  if (buf_[kPosConstant] != kConstant) return finish_candidate(FrameOutcome::kBadFraming);
  if (buf_[kPosCr] != kCr) return std::nullopt;  // maybe over-long: decide on the next bytes
  LexEvent ev{FrameOutcome::kOk, {}, kFrameSize};
  std::copy(buf_.begin(), buf_.end(), ev.frame.begin());
  buf_.clear();
  return ev;
}

LexEvent Lexer::finish_candidate(FrameOutcome outcome) {
  LexEvent ev{outcome, {}, buf_.size()};
  buf_.clear();
  return ev;
}

std::string_view outcome_name(FrameOutcome outcome) {
  switch (outcome) {
    case FrameOutcome::kOk:
      return "ok";
    case FrameOutcome::kBadLength:
      return "bad_length";
    case FrameOutcome::kBadFraming:
      return "bad_framing";
    case FrameOutcome::kBadDisplay:
      return "bad_display";
    case FrameOutcome::kNonDigit:
      return "non_digit";
    case FrameOutcome::kBadPolarity:
      return "bad_polarity";
    case FrameOutcome::kBadDecimals:
      return "bad_decimals";
    case FrameOutcome::kUnknownUnit:
      return "unknown_unit";
  }
  return "unknown";
}

}  // namespace windlog::lutron
