#include "drivers/lutron/parser.hpp"

namespace windlog::lutron {

void FrameParser::handle(const LexEvent& ev, const ReadingFn& on_reading,
                         const RejectFn& on_reject) {
  FrameOutcome outcome = ev.outcome;
  if (outcome == FrameOutcome::kOk) {
    auto reading = decode(ev.frame);
    if (reading) {
      counters_.count(FrameOutcome::kOk);
      if (on_reading) on_reading(*reading);
      return;
    }
    outcome = reading.error();
  }
  counters_.count(outcome);
  if (on_reject) on_reject(outcome, ev.length);
}

void FrameParser::feed(std::span<const std::uint8_t> bytes, const ReadingFn& on_reading,
                       const RejectFn& on_reject) {
  lexer_.feed(bytes, [&](const LexEvent& ev) { handle(ev, on_reading, on_reject); });
}

void FrameParser::finish(const RejectFn& on_reject) {
  lexer_.finish([&](const LexEvent& ev) { handle(ev, {}, on_reject); });
}

FrameCounters FrameParser::counters() const {
  FrameCounters c = counters_;
  c.garbage_bytes = lexer_.garbage_bytes();
  return c;
}

}  // namespace windlog::lutron
