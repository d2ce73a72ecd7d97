// windlog subscribe's own checks: a grid or spacing that no server accepts is bad input (exit 2)
// before any connection is made; the port below has nothing listening, so a check that let the
// value through would exit 1 instead.
#include <gtest/gtest.h>

#include "cli/cli_test_support.hpp"

namespace windlog::cli::testing {
namespace {

class CliSubscribe : public CliDbTest {};

TEST_F(CliSubscribe, BadGridOrSpacingIsBadInput) {
  struct Case {
    const char* legend;
    std::string args;
  };
  const Case cases[] = {
      {"zero columns", "--grid 0x4"},      {"negative rows", "--grid 4x-1"},
      {"not a grid", "--grid 4xa"},        {"fractional grid", "--grid 4.5x4"},
      {"zero spacing", "--spacing 0"},     {"negative spacing", "--spacing 0.5x-1"},
      {"not a spacing", "--spacing wide"},
  };
  for (const auto& c : cases) {
    const auto r = windlog("subscribe ws://127.0.0.1:9/v1/stream --timeout 2 " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.legend << ": " << r.err;
    EXPECT_NE(r.err.find("--grid is NXxNY"), std::string::npos) << c.legend << ": " << r.err;
  }
}

TEST_F(CliSubscribe, AGoodGridGetsAsFarAsConnecting) {
  // Port 9 (discard) on loopback refuses: a runtime failure, exit 1, not a usage error.
  const auto r = windlog("subscribe ws://127.0.0.1:9/v1/stream --timeout 2 --grid 4 --spacing 1");
  EXPECT_EQ(r.exit_code, 1) << r.err;
}

TEST_F(CliSubscribe, ABadUrlIsBadUsage) {
  const auto r = windlog("subscribe http://127.0.0.1:9/v1/stream");
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

}  // namespace
}  // namespace windlog::cli::testing
