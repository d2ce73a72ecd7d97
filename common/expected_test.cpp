#include "common/expected.hpp"

#include <gtest/gtest.h>

#include <string>

namespace windlog {
namespace {

Expected<int, std::string> parse_positive(int x) {
  if (x <= 0) return unexpected(std::string("not positive: ") + std::to_string(x));
  return x;
}

TEST(Expected, CarriesValueOrError) {
  auto ok = parse_positive(3);
  ASSERT_TRUE(ok.has_value());
  EXPECT_EQ(*ok, 3);
  auto bad = parse_positive(-2);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error(), "not positive: -2");
  EXPECT_EQ(bad.value_or(7), 7);
  EXPECT_THROW((void)bad.value(), std::logic_error);
}

TEST(Expected, VoidSpecialisation) {
  Expected<void, std::string> ok;
  EXPECT_TRUE(ok);
  Expected<void, std::string> bad = unexpected(std::string("disk full"));
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error(), "disk full");
}

}  // namespace
}  // namespace windlog
