#include "protocol/client_message.hpp"

#include <gtest/gtest.h>

#include <string>

namespace windlog::protocol {
namespace {

constexpr double kSensorHeightM = 3.0;

Expected<ClientMessage, ProtocolError> parse(const std::string& text, Limits limits = {}) {
  return parse_client_message(text, limits, kSensorHeightM);
}

const std::string kGood =
    R"({"type":"subscribe","grid":{"nx":16,"ny":8,"dx_m":0.5,"dy_m":0.25},"rate_hz":30})";

TEST(ClientMessage, MinimalSubscribeGetsDefaults) {
  auto m = parse(kGood);
  ASSERT_TRUE(m) << m.error().message;
  const auto& sub = std::get<SubscribeMsg>(*m).sub;
  EXPECT_EQ(sub.grid, (Grid{16, 8, 0.5, 0.25}));
  EXPECT_EQ(sub.rate_hz, 30.0);
  EXPECT_EQ(sub.height_m, kSensorHeightM);
  EXPECT_TRUE(sub.u && sub.v);
  EXPECT_FALSE(sub.samples || sub.fits);
  EXPECT_FALSE(sub.token.has_value());
}

TEST(ClientMessage, FullSubscribe) {
  auto m = parse(R"({"type":"subscribe","grid":{"nx":4,"ny":4,"dx_m":1,"dy_m":1},"rate_hz":60,
    "height_m":0.5,"components":["v"],"channels":["fits","samples"],"token":"s3"})");
  ASSERT_TRUE(m) << m.error().message;
  const auto& sub = std::get<SubscribeMsg>(*m).sub;
  EXPECT_EQ(sub.height_m, 0.5);
  EXPECT_FALSE(sub.u);
  EXPECT_TRUE(sub.v);
  EXPECT_TRUE(sub.samples && sub.fits);
  EXPECT_EQ(sub.token, "s3");
}

struct BadCase {
  const char* legend;
  std::string text;
  ErrorCode code;
  std::string field;
};

TEST(ClientMessage, EveryBadMessageNamesItsProblem) {
  const std::string grid = R"("grid":{"nx":4,"ny":4,"dx_m":1,"dy_m":1})";
  const std::vector<BadCase> cases = {
      {"not json", "{nope", ErrorCode::kBadJson, ""},
      {"array", "[1,2]", ErrorCode::kBadJson, ""},
      {"no type", R"({"grid":{}})", ErrorCode::kBadMessage, "type"},
      {"type not string", R"({"type":5})", ErrorCode::kBadMessage, "type"},
      {"unknown type", R"({"type":"dance"})", ErrorCode::kUnknownType, "type"},
      {"no grid", R"({"type":"subscribe","rate_hz":30})", ErrorCode::kBadField, "grid"},
      {"nx missing", R"({"type":"subscribe","grid":{"ny":4,"dx_m":1,"dy_m":1},"rate_hz":3})",
       ErrorCode::kBadField, "grid.nx"},
      {"nx float", R"({"type":"subscribe","grid":{"nx":4.5,"ny":4,"dx_m":1,"dy_m":1},"rate_hz":3})",
       ErrorCode::kBadField, "grid.nx"},
      {"nx zero", R"({"type":"subscribe","grid":{"nx":0,"ny":4,"dx_m":1,"dy_m":1},"rate_hz":3})",
       ErrorCode::kBadField, "grid.nx"},
      {"ny too big",
       R"({"type":"subscribe","grid":{"nx":4,"ny":65,"dx_m":1,"dy_m":1},"rate_hz":3})",
       ErrorCode::kBadField, "grid.ny"},
      {"dx zero", R"({"type":"subscribe","grid":{"nx":4,"ny":4,"dx_m":0,"dy_m":1},"rate_hz":3})",
       ErrorCode::kBadField, "grid.dx_m"},
      {"dy string",
       R"({"type":"subscribe","grid":{"nx":4,"ny":4,"dx_m":1,"dy_m":"1"},"rate_hz":3})",
       ErrorCode::kBadField, "grid.dy_m"},
      {"no rate", R"({"type":"subscribe",)" + grid + "}", ErrorCode::kBadField, "rate_hz"},
      {"rate too high", R"({"type":"subscribe",)" + grid + R"(,"rate_hz":61})",
       ErrorCode::kBadField, "rate_hz"},
      {"height negative", R"({"type":"subscribe",)" + grid + R"(,"rate_hz":6,"height_m":-1})",
       ErrorCode::kBadField, "height_m"},
      {"component unknown",
       R"({"type":"subscribe",)" + grid + R"(,"rate_hz":6,"components":["w"]})",
       ErrorCode::kBadField, "components"},
      {"component repeated",
       R"({"type":"subscribe",)" + grid + R"(,"rate_hz":6,"components":["u","u"]})",
       ErrorCode::kBadField, "components"},
      {"no components", R"({"type":"subscribe",)" + grid + R"(,"rate_hz":6,"components":[]})",
       ErrorCode::kBadField, "components"},
      {"channels not array", R"({"type":"subscribe",)" + grid + R"(,"rate_hz":6,"channels":"x"})",
       ErrorCode::kBadField, "channels"},
      {"token number", R"({"type":"subscribe",)" + grid + R"(,"rate_hz":6,"token":1})",
       ErrorCode::kBadField, "token"},
  };
  for (const auto& c : cases) {
    auto m = parse(c.text);
    ASSERT_FALSE(m) << c.legend;
    EXPECT_EQ(m.error().code, c.code) << c.legend << ": " << m.error().message;
    EXPECT_EQ(m.error().field, c.field) << c.legend;
    EXPECT_FALSE(m.error().message.empty()) << c.legend;
  }
}

// Bounds are printed as a client writes them: integers without a fraction.
TEST(ClientMessage, ErrorMessagesPrintBoundsExactly) {
  const std::string grid = R"("grid":{"nx":1,"ny":1,"dx_m":1,"dy_m":1})";
  struct Case {
    const char* legend;
    std::string text;
    const char* message;
  };
  const Case cases[] = {
      {"nx too big",
       R"({"type":"subscribe","grid":{"nx":999,"ny":1,"dx_m":1,"dy_m":1},"rate_hz":6})",
       "grid.nx must be an integer in [1, 256]"},
      {"ny missing", R"({"type":"subscribe","grid":{"nx":1,"dx_m":1,"dy_m":1},"rate_hz":6})",
       "missing grid.ny; grid.ny must be an integer in [1, 64]"},
      {"dx zero", R"({"type":"subscribe","grid":{"nx":1,"ny":1,"dx_m":0,"dy_m":1},"rate_hz":6})",
       "grid.dx_m must be a number in (0, 1000]"},
      {"rate too high", R"({"type":"subscribe",)" + grid + R"(,"rate_hz":61})",
       "rate_hz must be a number in [1, 60]"},
      {"height too low", R"({"type":"subscribe",)" + grid + R"(,"rate_hz":6,"height_m":0})",
       "height_m must be a number in [0.01, 200]"},
  };
  for (const auto& c : cases) {
    auto m = parse(c.text);
    ASSERT_FALSE(m) << c.legend;
    EXPECT_EQ(m.error().message, c.message) << c.legend;
  }
}

TEST(ClientMessage, LimitsComeFromTheServer) {
  Limits tight;
  tight.max_nx = 8;
  tight.max_rate_hz = 10;
  const std::string text =
      R"({"type":"subscribe","grid":{"nx":9,"ny":1,"dx_m":1,"dy_m":1},"rate_hz":5})";
  EXPECT_EQ(parse(text, tight).error().field, "grid.nx");
  EXPECT_TRUE(parse(text, Limits{}));
  EXPECT_EQ(parse(kGood, tight).error().field, "grid.nx");

  Limits few_cells;
  few_cells.max_grid_cells = 100;
  const std::string cells =
      R"({"type":"subscribe","grid":{"nx":11,"ny":10,"dx_m":1,"dy_m":1},"rate_hz":5})";
  EXPECT_EQ(parse(cells, few_cells).error().field, "grid");
  EXPECT_TRUE(parse(cells, Limits{}));
}

TEST(ClientMessage, OversizedMessageIsTooLarge) {
  Limits limits;
  limits.max_message_bytes = 32;
  auto m = parse(kGood, limits);
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().code, ErrorCode::kTooLarge);
}

TEST(ClientMessage, PingEchoesItsId) {
  auto m = parse(R"({"type":"ping","id":{"k":[1,2]}})");
  ASSERT_TRUE(m);
  EXPECT_EQ(std::get<PingMsg>(*m).id_json, R"({"k":[1,2]})");
  EXPECT_TRUE(std::holds_alternative<UnsubscribeMsg>(*parse(R"({"type":"unsubscribe"})")));
}

// The encoder clients use: what it writes is what the parser reads back.
TEST(SubscribeJson, MinimalRequestLeavesDefaultsToTheServer) {
  SubscribeRequest r;
  r.grid = {16, 8, 0.5, 0.25};
  r.rate_hz = 30;
  const std::string text = subscribe_json(r);
  EXPECT_EQ(
      text,
      R"({"grid":{"dx_m":0.5,"dy_m":0.25,"nx":16,"ny":8},"rate_hz":30.0,"type":"subscribe"})");
  auto m = parse(text);
  ASSERT_TRUE(m) << m.error().message;
  const auto& sub = std::get<SubscribeMsg>(*m).sub;
  EXPECT_EQ(sub.grid, r.grid);
  EXPECT_EQ(sub.rate_hz, 30.0);
  EXPECT_EQ(sub.height_m, kSensorHeightM);
  EXPECT_TRUE(sub.u && sub.v);
  EXPECT_FALSE(sub.samples || sub.fits);
  EXPECT_FALSE(sub.token.has_value());
}

TEST(SubscribeJson, EveryFieldRoundTrips) {
  SubscribeRequest r;
  r.grid = {4, 2, 1.5, 0.125};
  r.rate_hz = 12.5;
  r.height_m = 0.75;
  r.components = ComponentSet{false, true};
  r.channels = ChannelSet{true, true};
  r.token = "s3";
  EXPECT_EQ(
      subscribe_json(r),
      R"({"channels":["samples","fits"],"components":["v"],"grid":{"dx_m":1.5,"dy_m":0.125,"nx":4,)"
      R"("ny":2},"height_m":0.75,"rate_hz":12.5,"token":"s3","type":"subscribe"})");
  auto m = parse(subscribe_json(r));
  ASSERT_TRUE(m) << m.error().message;
  const auto& sub = std::get<SubscribeMsg>(*m).sub;
  EXPECT_EQ(sub.grid, r.grid);
  EXPECT_EQ(sub.rate_hz, 12.5);
  EXPECT_EQ(sub.height_m, 0.75);
  EXPECT_FALSE(sub.u);
  EXPECT_TRUE(sub.v);
  EXPECT_TRUE(sub.samples && sub.fits);
  EXPECT_EQ(sub.token, "s3");
}

TEST(SubscribeJson, AParsedSubscriptionReEncodesToItself) {
  for (const std::string& text :
       {kGood,
        std::string(R"({"type":"subscribe","grid":{"nx":4,"ny":4,"dx_m":1,"dy_m":1},)"
                    R"("rate_hz":60,"height_m":0.5,"components":["u"],"channels":["fits"]})"),
        std::string(R"({"type":"subscribe","grid":{"nx":1,"ny":64,"dx_m":0.1,"dy_m":1e-3},)"
                    R"("rate_hz":1,"token":"","channels":[]})")}) {
    auto first = parse(text);
    ASSERT_TRUE(first) << text << ": " << first.error().message;
    const auto& sub = std::get<SubscribeMsg>(*first).sub;
    auto again = parse(subscribe_json(subscribe_request(sub)));
    ASSERT_TRUE(again) << text << ": " << again.error().message;
    const auto& back = std::get<SubscribeMsg>(*again).sub;
    EXPECT_EQ(back.grid, sub.grid) << text;
    EXPECT_EQ(back.rate_hz, sub.rate_hz) << text;
    EXPECT_EQ(back.height_m, sub.height_m) << text;
    EXPECT_EQ(back.u, sub.u) << text;
    EXPECT_EQ(back.v, sub.v) << text;
    EXPECT_EQ(back.samples, sub.samples) << text;
    EXPECT_EQ(back.fits, sub.fits) << text;
    EXPECT_EQ(back.token, sub.token) << text;
  }
}

TEST(SubscribeJson, LeavesValidationToTheServer) {
  SubscribeRequest r;
  r.grid = {4, 4, 1, 1};
  r.rate_hz = 10;
  r.components = ComponentSet{false, false};
  EXPECT_NE(subscribe_json(r).find(R"("components":[])"), std::string::npos);
  EXPECT_EQ(parse(subscribe_json(r)).error().field, "components");
}

TEST(SubscribeJson, InvalidUtf8InTheTokenIsReplacedNotThrown) {
  SubscribeRequest r;
  r.grid = {4, 4, 1, 1};
  r.rate_hz = 10;
  r.token = "\xff";
  auto m = parse(subscribe_json(r));
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(std::get<SubscribeMsg>(*m).sub.token, "\xEF\xBF\xBD");  // U+FFFD
}

}  // namespace
}  // namespace windlog::protocol
