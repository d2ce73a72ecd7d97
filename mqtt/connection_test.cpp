#include "mqtt/connection.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

namespace windlog::mqtt {
namespace {

TEST(MqttBackoff, DoublesFromTheMinimumToTheCeilingWithinTheJitterBand) {
  ClientOptions o;
  o.reconnect_min_s = 0.5;
  o.reconnect_max_s = 30;
  for (int failures = 0; failures < 40; ++failures) {
    const double d = std::min(30.0, 0.5 * std::ldexp(1.0, std::min(failures, 30)));
    EXPECT_DOUBLE_EQ(backoff_s(o, failures, 0.0), d / 2) << failures;
    EXPECT_DOUBLE_EQ(backoff_s(o, failures, 1.0), d) << failures;
    const double mid = backoff_s(o, failures, 0.5);
    EXPECT_GT(mid, d / 2);
    EXPECT_LT(mid, d);
  }
  EXPECT_DOUBLE_EQ(backoff_s(o, 0, 7.0), 0.5) << "the random unit is clamped";
  EXPECT_DOUBLE_EQ(backoff_s(o, 1000000, 1.0), 30);
}

TEST(MqttConnack, NamesTheRefusalAndTellsAuthApart) {
  EXPECT_NE(connack_reason(5).find("CONNACK 5"), std::string::npos);
  EXPECT_NE(connack_reason(5).find("not authorised"), std::string::npos) << connack_reason(5);
  EXPECT_TRUE(is_auth_refusal(4));
  EXPECT_TRUE(is_auth_refusal(5));
  EXPECT_FALSE(is_auth_refusal(3));  // server unavailable: worth retrying soon
  EXPECT_FALSE(is_auth_refusal(0));
}

TEST(MqttPasswordFile, ReadsTheFirstLineAndRefusesMissingOrEmptyFiles) {
  const std::string dir = ::testing::TempDir();
  const std::string good = dir + "/windlog-mqtt-pw";
  {
    std::FILE* f = std::fopen(good.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("s3cret\r\nsecond line\n", f);
    std::fclose(f);
  }
  auto pw = read_password_file(good);
  ASSERT_TRUE(pw) << pw.error();
  EXPECT_EQ(*pw, "s3cret");
  auto missing = read_password_file(dir + "/windlog-no-such-file");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().find("windlog-no-such-file"), std::string::npos) << missing.error();
  const std::string empty = dir + "/windlog-mqtt-empty";
  std::fclose(std::fopen(empty.c_str(), "w"));
  auto none = read_password_file(empty);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().find("empty"), std::string::npos) << none.error();
}

}  // namespace
}  // namespace windlog::mqtt
