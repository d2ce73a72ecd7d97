#include "daemon/config.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cctype>
#include <fstream>
#include <regex>
#include <set>

#include "daemon/config_options.hpp"
#include "tests/paths.hpp"

namespace windlog::daemon {
namespace {

constexpr const char* kWebRoot = "/srv/web";

class ConfigTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/windlog-config-XXXXXX";
    const int fd = ::mkstemp(tmpl);
    ASSERT_GE(fd, 0);
    ::close(fd);
    path_ = tmpl;
  }
  void TearDown() override { ::unlink(path_.c_str()); }
  void write(const std::string& text) { std::ofstream(path_) << text; }
  Expected<Invocation, ConfigError> parse(std::vector<std::string> args) {
    args.insert(args.begin(), {"--config", path_});
    return parse_invocation(args, kWebRoot);
  }
  std::string path_;
};

TEST_F(ConfigTest, DefaultsAreTheDocumentedOnes) {
  write("");
  auto inv = parse({});
  ASSERT_TRUE(inv) << inv.error().message;
  const Config& c = inv->config;
  EXPECT_EQ(c.listen.address, "127.0.0.1");
  EXPECT_EQ(c.listen.port, 8765);
  EXPECT_EQ(c.device.port, "auto");
  EXPECT_EQ(c.device.clock, lutron::SampleClock::kHost);
  EXPECT_EQ(c.model.refit_every, 256);
  EXPECT_EQ(c.model.window, 1024);
  EXPECT_EQ(c.model.default_model, "case1");
  EXPECT_EQ(c.model.default_speed_ms, 3.81);  // case1's U
  EXPECT_EQ(c.site.terrain, "suburban");
  EXPECT_EQ(c.listen.web_root, kWebRoot);
  EXPECT_EQ(c.server.send_buffer_frames, 2);  // docs/operations.md, limits
  EXPECT_EQ(c.field.coherence.kind, wind::CoherenceKind::kDavenport);
  EXPECT_EQ(c.field.coherence.decay_u, 10.0);
  EXPECT_EQ(c.field.coherence.decay_v, 6.5);
  EXPECT_EQ(c.field.lateral, wind::LateralDomain::kLine);
  EXPECT_EQ(inv->action, Action::kRun);
}

// The defaults are the member initialisers; parsing derives the rest from them.
TEST_F(ConfigTest, DefaultsAreTheMemberInitialisers) {
  write("");
  auto inv = parse({});
  ASSERT_TRUE(inv) << inv.error().message;
  const Config& c = inv->config;
  const Config d;
  EXPECT_EQ(c.site.roughness_m, d.site.roughness_m);
  EXPECT_EQ(c.site.roughness_m, 0.3);
  EXPECT_EQ(c.site.terrain, d.site.terrain);
  EXPECT_EQ(c.site.alpha, d.site.alpha);
  EXPECT_EQ(c.listen.address, d.listen.address);
  EXPECT_EQ(c.listen.port, d.listen.port);
  EXPECT_EQ(c.field.seed, d.field.seed);
  EXPECT_EQ(c.server.limits.max_rate_hz, d.server.limits.max_rate_hz);
  // The site's values reach the module options that use them.
  EXPECT_EQ(c.fit.height_m, c.site.height_m);
  EXPECT_EQ(c.fit.roughness_m, c.site.roughness_m);
  EXPECT_EQ(c.field.sensor_height_m, c.site.height_m);
  EXPECT_EQ(c.field.alpha, c.site.alpha);
  EXPECT_EQ(c.field.initial_speed_ms, c.model.default_speed_ms);
  EXPECT_EQ(c.server.default_height_m, c.site.height_m);
}

TEST(ConfigHelp, NamesTheDefaultsFromTheInitialisers) {
  auto inv = parse_invocation({"--help"}, kWebRoot);
  ASSERT_TRUE(inv) << inv.error().message;
  // Boost wraps the help at 80 columns, also inside words: compare without white space.
  auto squeezed = [](std::string text) {
    std::erase_if(text, [](char ch) { return std::isspace(static_cast<unsigned char>(ch)); });
    return text;
  };
  const std::string help = squeezed(inv->help_text);
  for (const char* text : {"ADDR:PORT to listen on (default 127.0.0.1:8765)",
                           "config file (default /etc/windlogd/windlogd.conf)"}) {
    EXPECT_NE(help.find(squeezed(text)), std::string::npos) << text;
  }
  for (const OptionSpec& o : option_specs()) {
    EXPECT_NE(inv->help_text.find(std::string("--") + o.key), std::string::npos) << o.key;
  }
}

// systemd/windlogd.conf lists every option (set, or commented out) in its section.
TEST(ConfigExample, ListsEveryOption) {
  std::ifstream in(std::string(tests::kSourceDir) + "/systemd/windlogd.conf");
  ASSERT_TRUE(in);
  std::set<std::string> listed;
  std::string line, section;
  const std::regex section_re(R"(^\[(\w+)\])"), key_re(R"(^#?\s*(\w+)\s*=)");
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_search(line, m, section_re)) {
      section = m[1];
    } else if (std::regex_search(line, m, key_re) && !section.empty()) {
      listed.insert(section + "." + std::string(m[1]));
    }
  }
  for (const OptionSpec& o : option_specs()) EXPECT_TRUE(listed.count(o.key)) << o.key;
}

TEST_F(ConfigTest, FileValuesAndCommandLineOverrides) {
  write(
      "[device]\nport = /dev/ttyUSB3\nsample_clock = frames\n"
      "[site]\nheight_m = 2.5\nterrain = city\n"
      "[server]\nlisten = 127.0.0.1:9000\nmax_clients = 7\nsend_buffer_frames = 0\n");
  auto inv = parse({"--port", "/dev/anemometer", "--server.max_clients=9", "--check-config"});
  ASSERT_TRUE(inv) << inv.error().message;
  const Config& c = inv->config;
  EXPECT_EQ(inv->action, Action::kCheckConfig);
  EXPECT_EQ(c.device.port, "/dev/anemometer");  // alias beats the file
  EXPECT_EQ(c.device.clock, lutron::SampleClock::kFrames);
  EXPECT_EQ(c.site.height_m, 2.5);
  EXPECT_EQ(c.site.terrain, "city");
  EXPECT_EQ(c.site.roughness_m, 0.7);
  EXPECT_EQ(c.site.alpha, 0.33);
  EXPECT_EQ(c.listen.port, 9000);
  EXPECT_EQ(c.server.limits.max_clients, 9);  // dotted flag beats the file
  EXPECT_EQ(c.server.send_buffer_frames, 0);  // 0: the kernel autotunes
}

TEST_F(ConfigTest, RoughnessOnTheCommandLineReplacesTheFilesTerrain) {
  write("[site]\nterrain = city\n");
  auto inv = parse({"--roughness", "0.03"});
  ASSERT_TRUE(inv) << inv.error().message;
  EXPECT_EQ(inv->config.site.roughness_m, 0.03);
  EXPECT_EQ(inv->config.site.terrain, "open");  // nearest preset, for alpha
  EXPECT_EQ(inv->config.site.alpha, 0.14);
}

TEST_F(ConfigTest, EveryBadValueIsNamed) {
  struct Case {
    std::string file;
    std::vector<std::string> args;
    std::string names;  // expected in the message
  };
  const std::vector<Case> cases = {
      {"[site]\nterrain = city\nroughness_m = 0.1\n", {}, "site.terrain"},
      {"", {"--terrain", "moon"}, "site.terrain"},
      {"", {"--height", "-1"}, "site.height_m"},
      {"", {"--height", "abc"}, "site.height_m"},
      {"", {"--sample-clock", "gps"}, "device.sample_clock"},
      {"", {"--listen", "0.0.0.0:8765"}, "allow_remote"},
      {"", {"--listen", "127.0.0.1"}, "server.listen"},
      {"", {"--listen", "127.0.0.1:70000"}, "server.listen"},
      {"", {"--model.default", "case9"}, "model.default"},
      {"", {"--model.window", "10"}, "model.window"},
      {"", {"--server.max_rate_hz", "100"}, "server.max_rate_hz"},
      {"", {"--server.allow_remote", "maybe"}, "server.allow_remote"},
      {"", {"--log.level", "loud"}, "log.level"},
      {"", {"--server.send_buffer_frames", "-1"}, "server.send_buffer_frames"},
      {"", {"--server.send_buffer_frames", "2000"}, "server.send_buffer_frames"},
      {"[nosuch]\nkey = 1\n", {}, "nosuch.key"},
      {"", {"--field.coherence", "vonkarman"}, "field.coherence"},
      {"", {"--field.coherence_decay", "-1,6.5"}, "field.coherence_decay"},
      {"", {"--field.coherence_decay", "nan,6.5"}, "field.coherence_decay"},
      {"", {"--field.coherence_decay", "10"}, "field.coherence_decay"},
      {"[field]\ncoherence = iec\ncoherence_decay = 10,6\n", {}, "field.coherence_decay"},
      {"", {"--field.lateral", "torus"}, "field.lateral"},
      {"", {"--fit.prior", "case9"}, "fit.prior"},
      {"", {"--fit.prior_sd", "0"}, "fit.prior_sd"},
      {"", {"--fit.prior_sd", "-0.5"}, "fit.prior_sd"},
      {"", {"--fit.prior_sd", "inf"}, "fit.prior_sd"},
      {"", {"--fit.prior_peak_sd", "-1"}, "fit.prior_peak_sd"},
      {"", {"--fit.prior_centre", "nan,1"}, "fit.prior_centre"},
      {"", {"--fit.prior_centre", "1.5"}, "fit.prior_centre"},
      {"", {"--fit.prior_centre", "9,1"}, "fit.prior"},  // outside the fit's bounds
      {"[fit]\nprior = none\nprior_centre = 1,1\n", {}, "fit.prior"},
      {"", {"--fit.forgetting", "0"}, "fit.forgetting"},
      {"", {"--fit.forgetting", "1.5"}, "fit.forgetting"},
      {"", {"--fit.sequential", "sometimes"}, "fit.sequential"},
      {"", {"--speed", "2"}, "--speed needs --replay FILE"},
      {"", {"--exit-at-end"}, "--exit-at-end needs --replay FILE"},
      {"", {"--replay-start", "0"}, "--replay-start needs --replay FILE"},
      {"", {"--replay", ""}, "--replay: empty file name"},
      {"", {"--replay", "a.bin", "--speed=-1"}, "--speed: \"-1\""},
      {"", {"--replay", "a.bin", "--speed", "fast"}, "--speed: \"fast\""},
      {"", {"--replay", "a.bin", "--speed", "2x"}, "--speed: \"2x\""},
      {"", {"--replay", "a.bin", "--speed", "nan"}, "--speed: \"nan\""},
      {"", {"--replay", "a.bin", "--speed", "1e7"}, "--speed: \"1e7\""},
  };
  for (const auto& c : cases) {
    write(c.file);
    auto inv = parse(c.args);
    ASSERT_FALSE(inv) << c.names;
    EXPECT_NE(inv.error().message.find(c.names), std::string::npos)
        << c.names << ": " << inv.error().message;
  }
}

// --replay and its companions reach device.replay; without them no replay is asked for.
TEST_F(ConfigTest, ReplayFlagsFillTheReplayOptions) {
  write("");
  auto none = parse({});
  ASSERT_TRUE(none) << none.error().message;
  EXPECT_FALSE(none->config.device.replay.enabled());
  auto plain = parse({"--replay", "capture.bin"});
  ASSERT_TRUE(plain) << plain.error().message;
  EXPECT_EQ(plain->config.device.replay.path, "capture.bin");
  EXPECT_EQ(plain->config.device.replay.speed, 1.0);
  EXPECT_FALSE(plain->config.device.replay.exit_at_end);
  EXPECT_EQ(plain->config.device.replay.start, "");
  auto all = parse({"--replay", "bug.csv", "--speed", "0", "--exit-at-end", "--replay-start",
                    "2025-12-13T03:26:00Z"});
  ASSERT_TRUE(all) << all.error().message;
  const ReplayOptions& r = all->config.device.replay;
  EXPECT_EQ(r.path, "bug.csv");
  EXPECT_EQ(r.speed, 0.0);
  EXPECT_TRUE(r.exit_at_end);
  EXPECT_EQ(r.start, "2025-12-13T03:26:00Z");
  auto fast = parse({"--replay", "x.bin", "--speed", "12.5"});
  ASSERT_TRUE(fast) << fast.error().message;
  EXPECT_EQ(fast->config.device.replay.speed, 12.5);
}

// The live refit's prior: the terrain's Table 3 case by default, Kaimal where none, or as given.
TEST_F(ConfigTest, ThePriorFollowsTheTerrainUnlessGiven) {
  struct Case {
    std::string file;
    std::string source;
    double alpha, gamma, sd_ln;
  };
  const std::vector<Case> cases = {
      {"", "case1", 1.78, 2.1, wind::kDefaultShapeSdLn},
      {"[site]\nterrain = city\n", "case2", 1.70, 2.1, wind::kDefaultShapeSdLn},
      {"[site]\nterrain = open\n", "kaimal", 1.0, 1.0, wind::kDefaultShapeSdLn},
      {"[fit]\nprior = kaimal\nprior_sd = 0.3\n", "kaimal", 1.0, 1.0, 0.3},
      {"[fit]\nprior_centre = 1.5,1.2\n", "custom", 1.5, 1.2, wind::kDefaultShapeSdLn},
  };
  for (const auto& c : cases) {
    write(c.file);
    auto inv = parse({});
    ASSERT_TRUE(inv) << c.file << ": " << inv.error().message;
    const wind::FitPrior& p = inv->config.fit.prior;
    EXPECT_EQ(p.source, c.source) << c.file;
    EXPECT_NEAR(p.centre(wind::kPriorAlpha), c.alpha, 1e-12) << c.file;
    EXPECT_NEAR(p.centre(wind::kPriorGamma), c.gamma, 1e-12) << c.file;
    EXPECT_NEAR(p.sd_ln(wind::kPriorAlpha), c.sd_ln, 1e-12) << c.file;
    EXPECT_NEAR(p.sd_ln(wind::kPriorFm), wind::kDefaultPeakSdLn, 1e-12) << c.file;
  }
  write("[fit]\nprior_peak_sd = 0\n");
  auto no_peak = parse({});
  ASSERT_TRUE(no_peak) << no_peak.error().message;
  EXPECT_FALSE(no_peak->config.fit.prior.constrains(wind::kPriorFm));
  write("[fit]\nprior = none\nsequential = false\nforgetting = 0.8\n");
  auto inv = parse({});
  ASSERT_TRUE(inv) << inv.error().message;
  EXPECT_TRUE(inv->config.fit.prior.empty());
  EXPECT_FALSE(inv->config.refit.sequential.enabled);
  EXPECT_EQ(inv->config.refit.sequential.forgetting, 0.8);
}

TEST_F(ConfigTest, CoherenceOptionsBind) {
  write("[field]\ncoherence = davenport\ncoherence_decay = 12,8\nlateral = periodic\n");
  auto inv = parse({});
  ASSERT_TRUE(inv) << inv.error().message;
  EXPECT_EQ(inv->config.field.coherence.decay_u, 12.0);
  EXPECT_EQ(inv->config.field.coherence.decay_v, 8.0);
  EXPECT_EQ(inv->config.field.lateral, wind::LateralDomain::kPeriodic);
  write("");
  inv = parse({"--field.coherence", "none"});
  ASSERT_TRUE(inv) << inv.error().message;
  EXPECT_EQ(inv->config.field.coherence.kind, wind::CoherenceKind::kNone);
}

TEST_F(ConfigTest, RemoteListenNeedsAllowRemote) {
  write("[server]\nlisten = 0.0.0.0:8765\nallow_remote = true\ntoken = s3\n");
  auto inv = parse({});
  ASSERT_TRUE(inv) << inv.error().message;
  EXPECT_EQ(inv->config.listen.address, "0.0.0.0");
  EXPECT_EQ(inv->config.server.token, "s3");
}

TEST_F(ConfigTest, TheShippedExampleConfigIsValid) {
  auto inv = parse_invocation(
      {"--config", std::string(tests::kSourceDir) + "/systemd/windlogd.conf"}, kWebRoot);
  ASSERT_TRUE(inv) << inv.error().message;
  EXPECT_EQ(inv->config.store.db_path, "/var/lib/windlogd/windlog.db");
}

TEST(ListenAddress, ParsesV4V6AndLoopback) {
  auto v4 = parse_listen("127.0.0.1:8765");
  ASSERT_TRUE(v4);
  EXPECT_TRUE(v4->loopback);
  auto v6 = parse_listen("[::1]:99");
  ASSERT_TRUE(v6);
  EXPECT_EQ(v6->address, "::1");
  EXPECT_EQ(v6->port, 99);
  EXPECT_TRUE(v6->loopback);
  EXPECT_FALSE(parse_listen("[::]:80")->loopback);
  EXPECT_FALSE(parse_listen("192.168.1.2:80")->loopback);
  EXPECT_FALSE(parse_listen("::1:80"));
}

// Boost.ProgramOptions' error text never returns for a name containing its own placeholder
// (found by fuzz/fuzz_config); such names are refused up front. Without the guard these hang.
TEST(ConfigText, PercentInANameIsAnErrorNotAHang) {
  for (const char* text : {"a%original_token% = 1\n", "[s%original_token%]\nb = 1\n"}) {
    auto c = parse_config_text(text, "/web");
    ASSERT_FALSE(c) << text;
    EXPECT_NE(c.error().message.find("'%' in a section or option name"), std::string::npos);
  }
  auto inv = parse_invocation({"--bogus%original_token%"}, "/web");
  ASSERT_FALSE(inv);
  EXPECT_EQ(inv.error().code, ConfigErrorCode::kUsage);
  // '%' stays allowed in values.
  auto token = parse_config_text("[server]\ntoken = a%original_token%b\n", "/web");
  ASSERT_TRUE(token) << token.error().message;
  EXPECT_EQ(token->server.token, "a%original_token%b");
}

}  // namespace
}  // namespace windlog::daemon
