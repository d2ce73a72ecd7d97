// The `encoding` field of subscribe (docs/protocol.md section 3), apart from the other
// subscribe fields' tests in client_message_test.cpp.
#include <gtest/gtest.h>

#include <string>

#include "protocol/client_message.hpp"
#include "protocol/server_message.hpp"

namespace windlog::protocol {
namespace {

const std::string kPrefix =
    R"({"type":"subscribe","grid":{"nx":4,"ny":4,"dx_m":1,"dy_m":1},"rate_hz":30)";

Expected<ClientMessage, ProtocolError> parse(const std::string& text) {
  return parse_client_message(text, Limits{}, 3.0);
}

TEST(SubscribeEncoding, DefaultsToF32AndAcceptsF16) {
  struct Case {
    std::string extra;
    FrameEncoding want;
  };
  for (const Case& c :
       {Case{"", FrameEncoding::kF32}, Case{R"(,"encoding":"f32")", FrameEncoding::kF32},
        Case{R"(,"encoding":"f16")", FrameEncoding::kF16}}) {
    auto m = parse(kPrefix + c.extra + "}");
    ASSERT_TRUE(m) << c.extra << ": " << m.error().message;
    EXPECT_EQ(std::get<SubscribeMsg>(*m).sub.encoding, c.want) << c.extra;
  }
}

TEST(SubscribeEncoding, AnythingElseIsABadField) {
  for (const std::string bad : {R"("f64")", R"("F16")", "16", "null", R"(["f16"])"}) {
    auto m = parse(kPrefix + R"(,"encoding":)" + bad + "}");
    ASSERT_FALSE(m) << bad;
    EXPECT_EQ(m.error().code, ErrorCode::kBadField) << bad;
    EXPECT_EQ(m.error().field, "encoding") << bad;
    EXPECT_NE(m.error().message.find("\"f16\""), std::string::npos) << m.error().message;
  }
}

TEST(SubscribeEncoding, RoundTripsThroughSubscribeJsonAndIsEchoed) {
  SubscribeRequest r;
  r.grid = {4, 4, 1, 1};
  r.rate_hz = 30;
  EXPECT_EQ(subscribe_json(r).find("encoding"), std::string::npos);  // default left to the server
  r.encoding = FrameEncoding::kF16;
  EXPECT_NE(subscribe_json(r).find(R"("encoding":"f16")"), std::string::npos) << subscribe_json(r);
  auto m = parse(subscribe_json(r));
  ASSERT_TRUE(m) << m.error().message;
  const Subscription& sub = std::get<SubscribeMsg>(*m).sub;
  EXPECT_EQ(sub.encoding, FrameEncoding::kF16);
  EXPECT_EQ(subscribe_request(sub).encoding, FrameEncoding::kF16);
  EXPECT_NE(subscribed_json(sub, 2112).find(R"("encoding":"f16")"), std::string::npos);
}

}  // namespace
}  // namespace windlog::protocol
