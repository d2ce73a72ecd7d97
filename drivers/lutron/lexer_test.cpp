// gpsd-style lexer tables: {legend, bytes, expected outcomes in order, expected garbage bytes}.
#include "drivers/lutron/lexer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

namespace windlog::lutron {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes bytes(std::string_view s) {
  return Bytes(s.begin(), s.end());
}
// STX followed by `rest`: keeps "\x02" from swallowing the hex digits after it.
Bytes stx(std::string_view rest) {
  Bytes b(rest.size() + 1, kStx);
  std::copy(rest.begin(), rest.end(), b.begin() + 1);
  return b;
}
Bytes cat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

// The spec's example: upper display, m/s, positive, 2 decimals, 3.81.
const Bytes kGood = stx("41080200000381\r");
const Bytes kGoodLower = stx("42010100000215\r");

struct Case {
  const char* legend;
  Bytes input;
  std::vector<FrameOutcome> outcomes;
  std::uint64_t garbage;
  std::size_t pending = 0;  // bytes of an incomplete candidate left at the end
};

using O = FrameOutcome;

// clang-format off
std::vector<Case> cases() {
  return {
      {"one frame", kGood, {O::kOk}, 0},
      {"two frames in one chunk", cat({kGood, kGoodLower}), {O::kOk, O::kOk}, 0},
      {"leading garbage", cat({bytes("xyz\r\n\x7f"), kGood}), {O::kOk}, 6},
      {"leading garbage with digits", cat({bytes("0000381\r"), kGood}), {O::kOk}, 8},
      {"trailing garbage", cat({kGood, bytes("ab")}), {O::kOk}, 2},
      {"garbage between frames", cat({kGood, bytes("\xff\xfe"), kGood}), {O::kOk, O::kOk}, 2},
      {"truncated then good (STX cuts it)", cat({stx("410802000"), kGood}),
       {O::kBadLength, O::kOk}, 0},
      {"lone STX then good", cat({stx(""), kGood}), {O::kBadLength, O::kOk}, 0},
      {"15 bytes (CR early) then good", cat({stx("4108020000381\r"), kGood}),
       {O::kBadLength, O::kOk}, 0},
      {"17 bytes (CR late) then good", cat({stx("410802000003811\r"), kGood}),
       {O::kBadLength, O::kOk}, 0},
      {"20 bytes (CR late) then good", cat({stx("4108020000038111234\r"), kGood}),
       {O::kBadLength, O::kOk}, 0},
      {"wrong constant", cat({stx("51080200000381\r"), kGood}), {O::kBadFraming, O::kOk}, 0},
      {"wrong constant is decided at byte 16", cat({stx("510802000003811\r"), kGood}),
       {O::kBadFraming, O::kOk}, 1},
      {"wrong terminator", cat({stx("41080200000381\n"), kGood}), {O::kBadFraming, O::kOk}, 0},
      {"wrong terminator, noise, then good", cat({stx("41080200000381x"), bytes("abc"), kGood}),
       {O::kBadFraming, O::kOk}, 0},
      {"wrong terminator and no CR for 32 bytes",
       cat({stx("41080200000381"), Bytes(20, 'z'), kGood}), {O::kBadFraming, O::kOk}, 3},
      {"STX inside a bad candidate is a frame start", cat({stx("4108"), kGood, kGood}),
       {O::kBadLength, O::kOk, O::kOk}, 0},
      {"content errors pass the lexer (decoder's job)", stx("41xx02000003a1\r"), {O::kOk}, 0},
      {"incomplete at end stays pending", cat({kGood, stx("4108")}), {O::kOk}, 0, 5},
      {"only garbage", bytes("hello world"), {}, 11},
  };
}
// clang-format on

std::vector<FrameOutcome> lex(Lexer& lx, const Bytes& in, std::size_t chunk) {
  std::vector<FrameOutcome> got;
  for (std::size_t i = 0; i < in.size(); i += chunk) {
    const std::size_t n = std::min(chunk, in.size() - i);
    lx.feed(std::span(in.data() + i, n), [&](const LexEvent& ev) { got.push_back(ev.outcome); });
  }
  return got;
}

TEST(LexerTable, WholeChunk) {
  for (const auto& c : cases()) {
    Lexer lx;
    EXPECT_EQ(lex(lx, c.input, c.input.size() + 1), c.outcomes) << c.legend;
    EXPECT_EQ(lx.garbage_bytes(), c.garbage) << c.legend;
    EXPECT_EQ(lx.pending_bytes(), c.pending) << c.legend;
  }
}

TEST(LexerTable, EveryChunkSize) {
  for (const auto& c : cases()) {
    for (std::size_t chunk = 1; chunk <= c.input.size(); ++chunk) {
      Lexer lx;
      EXPECT_EQ(lex(lx, c.input, chunk), c.outcomes) << c.legend << " chunk " << chunk;
      EXPECT_EQ(lx.garbage_bytes(), c.garbage) << c.legend << " chunk " << chunk;
    }
  }
}

// A split at every byte offset of a two-frame stream yields both frames, byte-exact.
TEST(Lexer, SplitAtEveryOffset) {
  const Bytes in = cat({kGood, kGoodLower});
  for (std::size_t cut = 0; cut <= in.size(); ++cut) {
    Lexer lx;
    std::vector<RawFrame> frames;
    auto on = [&](const LexEvent& ev) {
      ASSERT_EQ(ev.outcome, FrameOutcome::kOk);
      frames.push_back(ev.frame);
    };
    lx.feed(std::span(in.data(), cut), on);
    lx.feed(std::span(in.data() + cut, in.size() - cut), on);
    ASSERT_EQ(frames.size(), 2u) << "cut " << cut;
    EXPECT_TRUE(std::equal(frames[0].begin(), frames[0].end(), kGood.begin())) << cut;
    EXPECT_TRUE(std::equal(frames[1].begin(), frames[1].end(), kGoodLower.begin())) << cut;
  }
}

TEST(Lexer, FinishReportsTruncatedCandidateOnce) {
  Lexer lx;
  const Bytes part = stx("41080");
  std::vector<LexEvent> evs;
  lx.feed(part, [&](const LexEvent& ev) { evs.push_back(ev); });
  EXPECT_TRUE(evs.empty());
  EXPECT_TRUE(lx.finish([&](const LexEvent& ev) { evs.push_back(ev); }));
  ASSERT_EQ(evs.size(), 1u);
  EXPECT_EQ(evs[0].outcome, FrameOutcome::kBadLength);
  EXPECT_EQ(evs[0].length, part.size());
  EXPECT_FALSE(lx.finish([&](const LexEvent& ev) { evs.push_back(ev); }));
  // After finish it hunts afresh: a following good frame is intact.
  lx.feed(kGood, [&](const LexEvent& ev) { evs.push_back(ev); });
  ASSERT_EQ(evs.size(), 2u);
  EXPECT_EQ(evs[1].outcome, FrameOutcome::kOk);
}

TEST(Lexer, FinishReportsAnOverlongCandidateAsBadFraming) {
  Lexer lx;
  std::vector<LexEvent> evs;
  lx.feed(stx("41080200000381xy"), [&](const LexEvent& ev) { evs.push_back(ev); });
  EXPECT_TRUE(evs.empty()) << "waiting to see whether a late CR makes it a wrong length";
  lx.finish([&](const LexEvent& ev) { evs.push_back(ev); });
  ASSERT_EQ(evs.size(), 1u);
  EXPECT_EQ(evs[0].outcome, FrameOutcome::kBadFraming);
}

}  // namespace
}  // namespace windlog::lutron
