#include "drivers/lutron/parser.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace windlog::lutron {
namespace {

std::vector<std::uint8_t> bytes(std::string_view s) {
  return {s.begin(), s.end()};
}

TEST(FrameParser, CountsEveryOutcomeAndGarbage) {
  const auto in = bytes(
      "junk"  // 4 garbage bytes
      "\x02"
      "41080200000381\r"  // ok
      "\x02"
      "4108"  // bad_length (cut by the next STX)
      "\x02"
      "42010100000215\r"  // ok
      "\x02"
      "41080200000381\n"  // bad_framing
      "\x02"
      "43080200000381\r"  // bad_display
      "\x02"
      "4108020000x381\r"  // non_digit
      "\x02"
      "41082200000381\r"  // bad_polarity
      "\x02"
      "41080700000381\r"  // bad_decimals
      "\x02"
      "41990200000381\r"  // unknown_unit
      "\x02"
      "41");  // pending: bad_length at finish()
  FrameParser p;
  std::vector<double> values;
  std::vector<FrameOutcome> rejects;
  p.feed(
      in, [&](const Reading& r) { values.push_back(r.value); },
      [&](FrameOutcome o, std::size_t) { rejects.push_back(o); });
  p.finish([&](FrameOutcome o, std::size_t) { rejects.push_back(o); });
  EXPECT_EQ(values, (std::vector<double>{3.81, 21.5}));
  const FrameCounters c = p.counters();
  EXPECT_EQ(c.ok(), 2u);
  EXPECT_EQ(c.get(FrameOutcome::kBadLength), 2u);
  EXPECT_EQ(c.get(FrameOutcome::kBadFraming), 1u);
  EXPECT_EQ(c.get(FrameOutcome::kBadDisplay), 1u);
  EXPECT_EQ(c.get(FrameOutcome::kNonDigit), 1u);
  EXPECT_EQ(c.get(FrameOutcome::kBadPolarity), 1u);
  EXPECT_EQ(c.get(FrameOutcome::kBadDecimals), 1u);
  EXPECT_EQ(c.get(FrameOutcome::kUnknownUnit), 1u);
  EXPECT_EQ(c.garbage_bytes, 4u);
  EXPECT_EQ(c.rejected(), 8u);
  EXPECT_EQ(rejects.size(), 8u);

  const auto j = nlohmann::json::parse(counters_json(c));
  EXPECT_EQ(j.at("ok"), 2);
  EXPECT_EQ(j.at("bad_length"), 2);
  EXPECT_EQ(j.at("unknown_unit"), 1);
  EXPECT_EQ(j.at("garbage_bytes"), 4);
  EXPECT_EQ(j.size(), kFrameOutcomeCount + 1);
}

}  // namespace
}  // namespace windlog::lutron
