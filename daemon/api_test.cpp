#include "daemon/api.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "store/store.hpp"
#include "store/test_support.hpp"

namespace windlog::daemon {
namespace {

using nlohmann::json;

StationSnapshot snapshot(const Config& config) {
  StationSnapshot s;
  s.config = &config;
  s.device_port = "/dev/anemometer";
  s.counters.refits = 7;
  s.counters.fits_failed = 2;
  s.counters.models_refused = 1;
  s.hub.frames_rendered = 10;
  s.hub.frames_delivered = 30;
  s.server.frames_dropped = 4;
  return s;
}

TEST(StatusJson, NamesEachRefitOutcomeAndKeepsTheFormerTotals) {
  const Config config;
  const json j = json::parse(status_json(snapshot(config)));
  EXPECT_EQ(j["refits"], 7);
  EXPECT_EQ(j["fits_failed"], 2);
  EXPECT_EQ(j["models_refused"], 1);
  EXPECT_EQ(j["refits_failed"], 3);  // both, as before the split
  EXPECT_EQ(j["frames_rendered"], 10);
  EXPECT_EQ(j["frames_queued"], 30);  // handed to the queues, dropped ones included
  EXPECT_EQ(j["frames_sent"], 30);    // its former name
  EXPECT_EQ(j["frames_dropped"], 4);
  EXPECT_TRUE(j["fit_age_s"].is_null());
  EXPECT_TRUE(j["last_sample_ms"].is_null());
  EXPECT_EQ(j["device"]["port"], "/dev/anemometer");
  EXPECT_FALSE(j.contains("store"));  // no store open
}

TEST(HelloJson, ComesFromTheConfigAndTheSnapshot) {
  Config config;
  config.site.station = "roof";
  config.server.token = "s3";
  const json j = json::parse(hello_json(snapshot(config)));
  EXPECT_EQ(j["station"], "roof");
  EXPECT_EQ(j["auth_required"], true);
  EXPECT_EQ(j["device"]["port"], "/dev/anemometer");
}

TEST(ApiGet, SpectrumIsUnavailableBeforeTheFirstFit) {
  const Config config;
  StoreApi store_api("/nonexistent/windlog.db");
  const auto r = api_get(snapshot(config), store_api, "/api/spectrum", {});
  EXPECT_EQ(r.status, 503u);
  EXPECT_EQ(api_get(snapshot(config), store_api, "/api/status", {}).status, 200u);
  EXPECT_EQ(api_get(snapshot(config), store_api, "/api/nothing", {}).status, 404u);
}

TEST(ApiGet, SessionFitsCarryStdErrorsThePriorAndWhatWasIdentified) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  store::testing::ScratchDir dir;
  const std::string path = dir.file("w.db");
  store::SessionId id = 0;
  {
    auto s = store::Store::open(path);
    ASSERT_TRUE(s) << s.error().describe();
    auto opened = s->open_session({0, "/dev/ttyUSB0", "", "", "site", 3, 0.3, "suburban", ""});
    ASSERT_TRUE(opened) << opened.error().describe();
    id = *opened;
    // A fit with a sequential case-1 prior on alpha and gamma only (the peak left free).
    store::FitRow fit;
    fit.session_id = id;
    fit.window_end_ms = 1023000;
    fit.sample_count = 1024;
    fit.params = {83762, 20941, 1.78, 1.57, 2.1};
    fit.std_error = {100, 50, 0.01, kNaN, 0.02};
    fit.fm = 0.043;
    fit.gm = 1.07;
    fit.fm_se = 0.002;
    fit.gm_se = kNaN;
    fit.converged = true;
    fit.mode = "free";
    fit.prior.source = "case1";
    fit.prior.sequential = true;
    fit.prior.alpha = 1.78;
    fit.prior.gamma = 2.1;
    fit.prior.alpha_sd_ln = 0.5;
    fit.prior.gamma_sd_ln = 0.4;
    fit.identified = {false, true, true, true};
    ASSERT_TRUE(s->insert_fit(fit));
    // A fit as read back from before priors: no source, nothing recorded.
    store::FitRow old;
    old.session_id = id;
    old.window_end_ms = 2047000;
    old.mode = "free";
    ASSERT_TRUE(s->insert_fit(old));
  }
  const Config config;
  StoreApi store_api(path);
  const auto r =
      api_get(snapshot(config), store_api, "/api/sessions/" + std::to_string(id) + "/fits", {});
  ASSERT_EQ(r.status, 200u) << r.body;
  const json j = json::parse(r.body);
  ASSERT_EQ(j.size(), 2u);
  const json& f = j[0];
  EXPECT_EQ(f["A_se"], 100);
  EXPECT_EQ(f["B_se"], 50);
  EXPECT_EQ(f["alpha_se"], 0.01);
  EXPECT_TRUE(f["beta_se"].is_null());
  EXPECT_EQ(f["gamma_se"], 0.02);
  EXPECT_EQ(f["fm_se"], 0.002);
  EXPECT_TRUE(f["gm_se"].is_null());
  EXPECT_EQ(f["prior"]["source"], "case1");
  EXPECT_EQ(f["prior"]["sequential"], true);
  EXPECT_EQ(f["prior"]["centre"]["alpha"], 1.78);
  EXPECT_EQ(f["prior"]["centre"]["gamma"], 2.1);
  EXPECT_TRUE(f["prior"]["centre"]["fm"].is_null());
  EXPECT_TRUE(f["prior"]["centre"]["gm"].is_null());
  EXPECT_EQ(f["prior"]["sd_ln"]["alpha"], 0.5);
  EXPECT_EQ(f["prior"]["sd_ln"]["gamma"], 0.4);
  EXPECT_TRUE(f["prior"]["sd_ln"]["fm"].is_null());
  EXPECT_TRUE(f["prior"]["sd_ln"]["gm"].is_null());
  EXPECT_EQ(f["identified"], (json{{"alpha", false}, {"gamma", true}, {"fm", true}, {"gm", true}}));
  EXPECT_EQ(f["mode"], "free");  // the former keys stay
  EXPECT_EQ(f["fm"], 0.043);

  const json& o = j[1];
  EXPECT_EQ(o["prior"]["source"], "");
  EXPECT_EQ(o["prior"]["sequential"], false);
  for (const char* key : {"alpha", "gamma", "fm", "gm"}) {
    SCOPED_TRACE(key);
    EXPECT_TRUE(o["prior"]["centre"][key].is_null());
    EXPECT_TRUE(o["prior"]["sd_ln"][key].is_null());
    EXPECT_TRUE(o["identified"][key].is_null());
  }
  EXPECT_TRUE(o["fm_se"].is_null());
  EXPECT_TRUE(o["gm_se"].is_null());
}

// docs/protocol.md section 10: a parameter without the documented syntax is 400; a well-formed
// session id that names no session is 404; a range that selects nothing is 200, empty.
TEST(ApiGet, ParametersAreCheckedBySyntaxThenLookedUp) {
  store::testing::ScratchDir dir;
  const std::string path = dir.file("w.db");
  store::SessionId id = 0;
  {
    auto s = store::Store::open(path);
    ASSERT_TRUE(s) << s.error().describe();
    auto opened = s->open_session({0, "/dev/ttyUSB0", "", "", "site", 3, 0.3, "suburban", ""});
    ASSERT_TRUE(opened) << opened.error().describe();
    id = *opened;
    for (std::int64_t t_ms : {1000, 2000, 3000}) {
      ASSERT_TRUE(s->append(id, store::SampleRow{t_ms, 3.5, store::kNoTemperature, "08", 0}));
    }
    ASSERT_TRUE(s->flush());
  }
  const Config config;
  StoreApi store_api(path);
  const std::string sid = std::to_string(id);
  using Query = std::map<std::string, std::string>;
  struct Case {
    const char* legend;
    std::string path;
    Query query;
    unsigned status;
    std::size_t rows;  // t_ms entries of a 200 /samples answer
  };
  const Case cases[] = {
      {"id not a number", "/api/sessions/abc", {}, 400, 0},
      {"id fractional", "/api/sessions/1.5", {}, 400, 0},
      {"id beyond 64 bits", "/api/sessions/99999999999999999999", {}, 400, 0},
      {"id empty", "/api/sessions//fits", {}, 400, 0},
      {"id negative", "/api/sessions/-1", {}, 404, 0},
      {"id unknown", "/api/sessions/999999/samples", {}, 404, 0},
      {"unknown sub-path", "/api/sessions/" + sid + "/nothing", {}, 404, 0},
      {"from not integer", "/api/sessions/" + sid + "/samples", Query{{"from", "1.5"}}, 400, 0},
      {"to ISO text", "/api/sessions/" + sid + "/samples", Query{{"to", "2025-01-01"}}, 400, 0},
      {"all samples", "/api/sessions/" + sid + "/samples", {}, 200, 3},
      {"from <= t < to", "/api/sessions/" + sid + "/samples",
       Query{{"from", "2000"}, {"to", "3000"}}, 200, 1},
      {"from > to", "/api/sessions/" + sid + "/samples", Query{{"from", "3000"}, {"to", "1000"}},
       200, 0},
      {"from == to", "/api/sessions/" + sid + "/samples", Query{{"from", "2000"}, {"to", "2000"}},
       200, 0},
      {"unknown parameter ignored", "/api/sessions/" + sid + "/samples", Query{{"limit", "x"}}, 200,
       3},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.legend);
    const auto r = api_get(snapshot(config), store_api, c.path, c.query);
    EXPECT_EQ(r.status, c.status) << r.body;
    const json j = json::parse(r.body);
    if (c.status != 200) {
      EXPECT_TRUE(j["error"].is_string()) << r.body;
    } else {
      EXPECT_EQ(j["t_ms"].size(), c.rows) << r.body;
      EXPECT_EQ(j["speed_ms"].size(), c.rows) << r.body;
      EXPECT_EQ(j["truncated"], false);
    }
  }
}

}  // namespace
}  // namespace windlog::daemon
