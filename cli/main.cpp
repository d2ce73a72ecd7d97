// windlog: query, fit and synthesize wind records. The only translation unit that includes CLI11.
#include <CLI/CLI.hpp>

#include <cstdlib>
#include <string>

#include "cli/commands.hpp"

int main(int argc, char** argv) {
  using namespace windlog::cli;
  CLI::App app{"windlog: query, fit and synthesize wind records (windlogd)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("windlog 0.1.0"));
  int rc = kExitOk;

  // ---- section: science (issue #2) -----------------------------------------------------------
  PaperOptions paper;
  auto* paper_cmd = app.add_subcommand("paper", "Recompute the paper's Tables 1 and 3");
  paper_cmd->add_flag("--json", paper.json, "Print JSON");
  paper_cmd->callback([&] { rc = run_paper(paper); });

  // ---- end of sections -----------------------------------------------------------------------

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  }
  return rc;
}
