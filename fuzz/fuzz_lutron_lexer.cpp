// Fuzz target: Lutron lexer and FrameParser over an arbitrary byte stream.
// Input: byte 0 picks the chunk sizes the stream is fed in; the rest is the stream.
// Properties:
//   - every kOk frame has STX, '4' and CR where the frame format puts them, and decode() of it
//     never reports kBadFraming (the lexer and decoder agree on framing);
//   - candidate lengths follow the lexer's contract (16 for kOk, < 16 or within the over-long
//     window otherwise) and no byte is lost: garbage + consumed + pending == bytes fed;
//   - feeding the stream in chunks yields exactly the events of feeding it byte by byte;
//   - FrameParser's counters add up to the lexer's events and decode() outcomes.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "drivers/lutron/decoder.hpp"
#include "drivers/lutron/lexer.hpp"
#include "drivers/lutron/parser.hpp"
#include "fuzz/check.hpp"

namespace {

using namespace windlog::lutron;

struct Trace {
  std::vector<LexEvent> events;
  std::uint64_t garbage = 0;
  std::size_t pending = 0;
};

bool same(const LexEvent& a, const LexEvent& b) {
  return a.outcome == b.outcome && a.length == b.length &&
         (a.outcome != FrameOutcome::kOk || a.frame == b.frame);
}

Trace lex(std::span<const std::uint8_t> stream, std::size_t chunk) {
  Trace t;
  Lexer lexer;
  auto on_event = [&](const LexEvent& ev) { t.events.push_back(ev); };
  for (std::size_t at = 0; at < stream.size(); at += chunk) {
    lexer.feed(stream.subspan(at, std::min(chunk, stream.size() - at)), on_event);
  }
  t.pending = lexer.pending_bytes();
  t.garbage = lexer.garbage_bytes();
  return t;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::size_t chunk = 1 + data[0] % 37;
  const std::span<const std::uint8_t> stream(data + 1, size - 1);

  const Trace whole = lex(stream, stream.size() + 1);
  const Trace split = lex(stream, chunk);
  FUZZ_CHECK(whole.events.size() == split.events.size(), "chunking changed the event count");
  for (std::size_t i = 0; i < whole.events.size(); ++i) {
    FUZZ_CHECK(same(whole.events[i], split.events[i]), "chunking changed an event");
  }
  FUZZ_CHECK(whole.garbage == split.garbage && whole.pending == split.pending,
             "chunking changed the garbage or pending count");

  std::uint64_t consumed = 0;
  FrameCounters expected;
  for (const LexEvent& ev : whole.events) {
    consumed += ev.length;
    switch (ev.outcome) {
      case FrameOutcome::kOk: {
        FUZZ_CHECK(ev.length == kFrameSize, "kOk frame of the wrong length");
        FUZZ_CHECK(ev.frame[kPosStx] == kStx && ev.frame[kPosConstant] == kConstant &&
                       ev.frame[kPosCr] == kCr,
                   "kOk frame fails the frame format");
        const auto reading = decode(ev.frame);
        FUZZ_CHECK(reading || reading.error() != FrameOutcome::kBadFraming,
                   "decoder rejects the framing of a lexed frame");
        expected.count(reading ? FrameOutcome::kOk : reading.error());
        break;
      }
      case FrameOutcome::kBadLength:
        FUZZ_CHECK(ev.length >= 1 && ev.length <= kMaxOverlong && ev.length != kFrameSize,
                   "kBadLength candidate of an impossible length");
        expected.count(ev.outcome);
        break;
      case FrameOutcome::kBadFraming:
        FUZZ_CHECK(ev.length >= kFrameSize && ev.length <= kMaxOverlong,
                   "kBadFraming candidate of an impossible length");
        expected.count(ev.outcome);
        break;
      default:
        FUZZ_CHECK(false, "lexer emitted a decoder outcome");
    }
  }
  FUZZ_CHECK(whole.pending < kMaxOverlong, "lexer holds more than the over-long window");
  FUZZ_CHECK(whole.garbage + consumed + whole.pending == stream.size(),
             "lexer lost or invented bytes");

  // The parser (lexer + decoder + counters, what ingest runs) must agree with the above.
  FrameParser parser;
  std::uint64_t readings = 0;
  std::uint64_t rejects = 0;
  parser.feed(
      stream, [&](const Reading&) { ++readings; }, [&](FrameOutcome, std::size_t) { ++rejects; });
  const FrameCounters got = parser.counters();
  FUZZ_CHECK(got.ok() == readings && got.rejected() == rejects, "parser callbacks != counters");
  expected.garbage_bytes = whole.garbage;
  FUZZ_CHECK(got == expected, "parser counters differ from lexer + decoder outcomes");
  parser.finish();
  FUZZ_CHECK(parser.counters().rejected() == rejects + (whole.pending > 0 ? 1 : 0),
             "finish() must count exactly the pending candidate");
  return 0;
}
