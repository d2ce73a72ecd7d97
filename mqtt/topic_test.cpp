#include "mqtt/topic.hpp"

#include <gtest/gtest.h>

namespace windlog::mqtt {
namespace {

TEST(TopicPrefix, AcceptsNamesAndRefusesWildcardsNulAndEmptyLevels) {
  for (const char* ok : {"windlog/am4204", "a", "site/é/x", "homeassistant", "a b/c-d_e"}) {
    EXPECT_TRUE(check_topic_prefix(ok)) << ok;
  }
  struct Case {
    std::string text;
    const char* reason;
  };
  const Case bad[] = {
      {"", "empty"},
      {"windlog/+", "wildcard"},
      {"windlog/#", "wildcard"},
      {"wind+log", "wildcard"},
      {std::string("wind\0log", 8), "NUL"},
      {"/windlog", "starts or ends"},
      {"windlog/", "starts or ends"},
      {"windlog//x", "empty level"},
      {"wind\x01log", "UTF-8"},
      {"wind\xC3(", "UTF-8"},
      {"wind\xED\xA0\x80", "UTF-8"},  // a UTF-16 surrogate
      {"wind\xC0\xAF", "UTF-8"},      // overlong
      {std::string(201, 'a'), "longer"},
  };
  for (const auto& c : bad) {
    auto r = check_topic_prefix(c.text);
    ASSERT_FALSE(r) << c.text;
    EXPECT_NE(r.error().find(c.reason), std::string::npos) << r.error();
  }
}

TEST(TopicFilter, WildcardsOnlyAsWholeLevels) {
  for (const char* ok : {"windlog/+/sample", "windlog/#", "#", "+", "+/+/state", "a/b"}) {
    EXPECT_TRUE(check_topic_filter(ok)) << ok;
  }
  for (const char* bad : {"windlog/+x/sample", "windlog/#/sample", "wind#", "a//b", ""}) {
    EXPECT_FALSE(check_topic_filter(bad)) << bad;
  }
}

TEST(TopicFilter, MatchesAsTheBrokerDoes) {
  struct Case {
    const char* filter;
    const char* topic;
    bool match;
  };
  const Case cases[] = {
      {"windlog/+/sample", "windlog/s1/sample", true},
      {"windlog/+/sample", "windlog/s1/state", false},
      {"windlog/+/sample", "windlog/a/b/sample", false},
      {"windlog/#", "windlog", true},
      {"windlog/#", "windlog/s1/sample", true},
      {"#", "anything/at/all", true},
      {"a/b", "a/b", true},
      {"a/b", "a/b/c", false},
      {"a/+", "a", false},
  };
  for (const auto& c : cases) {
    EXPECT_EQ(topic_matches(c.filter, c.topic), c.match) << c.filter << " " << c.topic;
  }
}

TEST(DiscoveryId, KeepsOnlyWhatHomeAssistantAllows) {
  EXPECT_EQ(discovery_id("am4204"), "am4204");
  EXPECT_EQ(discovery_id("roof mast/2"), "roof_mast_2");
  EXPECT_EQ(discovery_id("A-b_C"), "A-b_C");
  EXPECT_EQ(discovery_id(""), "_");
  EXPECT_EQ(discovery_id("é"), "__");
}

}  // namespace
}  // namespace windlog::mqtt
