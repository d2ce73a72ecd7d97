#include "mqtt/payload.hpp"

#include <gtest/gtest.h>

namespace windlog::mqtt {
namespace {

TEST(SamplePayload, RoundTrips) {
  SamplePayload s{{"roof", 7}, 1700000000123, 3.25, 21.5, "08", 4};
  auto back = parse_sample(to_json(s).dump());
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->origin.station, "roof");
  EXPECT_EQ(back->origin.session, 7);
  EXPECT_EQ(back->t_ms, s.t_ms);
  EXPECT_DOUBLE_EQ(back->wind_speed_m_s, 3.25);
  ASSERT_TRUE(back->temperature_c);
  EXPECT_DOUBLE_EQ(*back->temperature_c, 21.5);
  EXPECT_EQ(back->unit, "08");
  EXPECT_EQ(back->flags, 4u);
  s.temperature_c.reset();
  EXPECT_EQ(to_json(s)["temperature_C"], nullptr);
  EXPECT_FALSE(parse_sample(to_json(s).dump())->temperature_c);
}

TEST(SamplePayload, SortsRefusalsIntoNotJsonForeignAndMalformed) {
  struct Case {
    const char* text;
    PayloadError code;
  };
  const Case cases[] = {
      {"", PayloadError::kNotJson},
      {"{\"windlog\":1,", PayloadError::kNotJson},
      {"\xff\xfe", PayloadError::kNotJson},
      {"[1,2]", PayloadError::kForeign},
      {"{\"temperature\":20}", PayloadError::kForeign},  // someone else's sensor
      {"{\"windlog\":2,\"station\":\"s\",\"session\":1,\"t_ms\":1,\"wind_speed_m_s\":1}",
       PayloadError::kForeign},
      {"{\"windlog\":\"1\"}", PayloadError::kForeign},
      {"{\"windlog\":1}", PayloadError::kMalformed},
      {"{\"windlog\":1,\"station\":\"\",\"session\":1,\"t_ms\":1,\"wind_speed_m_s\":1}",
       PayloadError::kMalformed},
      {"{\"windlog\":1,\"station\":\"s\",\"session\":1.5,\"t_ms\":1,\"wind_speed_m_s\":1}",
       PayloadError::kMalformed},
      {"{\"windlog\":1,\"station\":\"s\",\"session\":1,\"wind_speed_m_s\":1}",
       PayloadError::kMalformed},
      {"{\"windlog\":1,\"station\":\"s\",\"session\":1,\"t_ms\":1,\"wind_speed_m_s\":-1}",
       PayloadError::kMalformed},
      {"{\"windlog\":1,\"station\":\"s\",\"session\":1,\"t_ms\":1,\"wind_speed_m_s\":\"3\"}",
       PayloadError::kMalformed},
      {"{\"windlog\":1,\"station\":\"s\",\"session\":1,\"t_ms\":1,\"wind_speed_m_s\":1,"
       "\"temperature_C\":\"hot\"}",
       PayloadError::kMalformed},
      {"{\"windlog\":1,\"station\":\"s\",\"session\":1,\"t_ms\":1,\"wind_speed_m_s\":1,"
       "\"flags\":-3}",
       PayloadError::kMalformed},
  };
  for (const auto& c : cases) {
    auto r = parse_sample(c.text);
    ASSERT_FALSE(r) << c.text;
    EXPECT_EQ(r.error().code, c.code) << c.text << ": " << r.error().message;
  }
}

TEST(StatePayload, ReadsTheSiteAndRefusesAStateWithout) {
  const char* good =
      R"({"windlog":1,"station":"roof","session":3,"session_started_ms":1000,"t_ms":5,)"
      R"("site":{"name":"Roof","height_m":10,"roughness_m":0.3,"terrain":"suburban"}})";
  auto s = parse_state(good);
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(s->origin.session, 3);
  EXPECT_EQ(s->session_started_ms, 1000);
  EXPECT_EQ(s->site.name, "Roof");
  EXPECT_DOUBLE_EQ(s->site.height_m, 10);
  EXPECT_EQ(s->site.terrain, "suburban");
  for (const char* bad : {
           R"({"windlog":1,"station":"roof","session":3,"session_started_ms":1000})",
           R"({"windlog":1,"station":"roof","session":3,"session_started_ms":1000,)"
           R"("site":{"height_m":0,"roughness_m":0.3}})",
           R"({"windlog":1,"station":"roof","session":3,"site":{"height_m":1,"roughness_m":1}})",
       }) {
    auto r = parse_state(bad);
    ASSERT_FALSE(r) << bad;
    EXPECT_EQ(r.error().code, PayloadError::kMalformed);
  }
}

}  // namespace
}  // namespace windlog::mqtt
