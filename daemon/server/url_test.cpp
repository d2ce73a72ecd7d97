#include "daemon/server/url.hpp"

#include <gtest/gtest.h>

namespace windlog::daemon::server {
namespace {

TEST(Url, SplitsPathAndDecodesQuery) {
  const Target t = split_target("/api/sessions/3/samples?from=10&to=2%30&x&bad=%zz");
  EXPECT_EQ(t.path, "/api/sessions/3/samples");
  EXPECT_EQ(t.query.at("from"), "10");
  EXPECT_EQ(t.query.at("to"), "20");
  EXPECT_EQ(t.query.at("x"), "");
  EXPECT_FALSE(t.query.count("bad"));
  EXPECT_TRUE(split_target("/plain").query.empty());
}

TEST(Url, PercentDecodeRejectsBadEscapesAndNul) {
  EXPECT_EQ(percent_decode("a%20b"), "a b");
  EXPECT_EQ(percent_decode("a+b"), "a+b");
  EXPECT_FALSE(percent_decode("%2"));
  EXPECT_FALSE(percent_decode("%"));
  EXPECT_FALSE(percent_decode("%g0"));
  EXPECT_FALSE(percent_decode("a%00"));
}

TEST(Url, TokensCompareByContent) {
  EXPECT_TRUE(tokens_equal("s3cret", "s3cret"));
  EXPECT_FALSE(tokens_equal("s3cret", "s3creT"));
  EXPECT_FALSE(tokens_equal("s3cret", "s3cre"));
  EXPECT_FALSE(tokens_equal("", "x"));
}

}  // namespace
}  // namespace windlog::daemon::server
