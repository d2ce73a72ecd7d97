// windlog collect's command line through the built binary: usage errors (exit 2, nothing
// created), an unopenable database (exit 1), and a run without a broker that ends at
// --duration with an all-zero summary. The archive rules: cli_collect_test.cpp.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/cli_test_support.hpp"

namespace windlog::cli {
namespace {

using testing::RunResult;

class CliCollectCommand : public testing::CliDbTest {};

TEST_F(CliCollectCommand, UsageErrorsExitTwoWithAMessage) {
  struct Case {
    std::string args, message;
  };
  const std::vector<Case> cases = {
      {"--broker http://127.0.0.1:1883", "--broker"},
      {"--broker mqtt://127.0.0.1:99999", "--broker"},
      {"--broker ''", "--broker"},
      {"--broker mqtt://127.0.0.1:1 --topics 'a/+x'", "a/+x"},
      {"--broker mqtt://127.0.0.1:1 --topics 'windlog/#/sample'", "windlog/#/sample"},
      {"--broker mqtt://127.0.0.1:1 --topics ''", "--topics"},
      {"--broker mqtt://127.0.0.1:1 --username u --password-file /nonexistent/pw",
       "/nonexistent/pw"},
      {"--broker mqtt://127.0.0.1:1 --password-file /etc/hostname", "--username"},
      {"--broker mqtts://127.0.0.1:1 --ca-file /nonexistent/ca.pem", "/nonexistent/ca.pem"},
      {"--broker mqtt://127.0.0.1:1 --ca-file /etc/hostname", "mqtts"},
      {"--broker mqtt://127.0.0.1:1 --qos 2", "--qos"},
      {"--broker mqtt://127.0.0.1:1 --client-id ''", "--client-id"},
      {"--broker mqtt://127.0.0.1:1 --duration -1", "--duration"},
      {"", "--broker"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.args);
    const RunResult r = windlog("collect --db '" + file("usage.db") + "' " + c.args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_EQ(r.out, "");
  }
  EXPECT_FALSE(std::filesystem::exists(file("usage.db"))) << "a usage error must not create it";
}

TEST_F(CliCollectCommand, AnUnopenableStoreExitsOne) {
  const RunResult r = windlog("collect --broker mqtt://127.0.0.1:1 --duration 0.1 --db '" +
                              file("no/such/x.db") + "'");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("no/such/x.db"), std::string::npos) << r.err;
}

TEST_F(CliCollectCommand, WithoutABrokerItStopsAtTheDurationWithAZeroSummary) {
  // Port 1 on loopback refuses at once: the subscriber keeps retrying until the duration ends.
  const RunResult r = windlog("collect --broker mqtt://127.0.0.1:1 --duration 0.5 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out, nullptr, false);
  ASSERT_TRUE(j.is_object()) << r.out;
  const std::vector<std::string> keys = {"stations",       "sessions", "samples",   "duplicates",
                                         "not_json",       "foreign",  "malformed", "ignored",
                                         "buffer_dropped", "refused",  "connects"};
  EXPECT_EQ(j.size(), keys.size()) << r.out;
  for (const auto& k : keys) EXPECT_EQ(j.value(k, -1), 0) << k;
  EXPECT_NE(r.err.find("Connection refused"), std::string::npos) << r.err;
  // The database is created (and would be recovered) like any writer's.
  auto s = open_store(true).list_sessions();
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->empty());
}

}  // namespace
}  // namespace windlog::cli
