#pragma once
// Lexer + decoder + counters: bytes in, readings out. What the serial transport, the replay path
// and `windlog monitor` all use, so the field and the tests run the same code. Pure.

#include <cstdint>
#include <functional>
#include <span>

#include "drivers/lutron/counters.hpp"
#include "drivers/lutron/decoder.hpp"
#include "drivers/lutron/lexer.hpp"

namespace windlog::lutron {

class FrameParser {
 public:
  using ReadingFn = std::function<void(const Reading&)>;
  // Optional: every rejected candidate with its outcome (for logging); never called for kOk.
  using RejectFn = std::function<void(FrameOutcome, std::size_t length)>;

  void feed(std::span<const std::uint8_t> bytes, const ReadingFn& on_reading,
            const RejectFn& on_reject = {});
  // End of stream or disconnect: counts an incomplete candidate as kBadLength.
  void finish(const RejectFn& on_reject = {});

  // Counters so far, including the lexer's garbage bytes.
  FrameCounters counters() const;

 private:
  void handle(const LexEvent& ev, const ReadingFn& on_reading, const RejectFn& on_reject);

  Lexer lexer_;
  FrameCounters counters_;  // garbage_bytes is taken from the lexer on read
};

}  // namespace windlog::lutron
