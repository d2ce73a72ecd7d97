// windlogd: the wind station daemon. Parses the configuration (and reads a --replay file), runs
// the App on one event loop, and exits 0 after SIGTERM (or at the end of a replay with
// --exit-at-end), 1 on a fatal start-up error, 2 on bad usage/config or a bad replay file.
#include "common/net.hpp"

#include <boost/asio/io_context.hpp>
#include <csignal>
#include <filesystem>
#include <iostream>

#include "common/clock.hpp"
#include "daemon/app.hpp"
#include "daemon/config.hpp"
#include "daemon/log.hpp"
#include "daemon/replay_file.hpp"

namespace {

// The installed web assets if present, else the source tree's web/ (running from a build dir).
std::string default_web_root() {
  std::error_code ec;
  if (std::filesystem::is_directory(WINDLOGD_INSTALL_WEB_ROOT, ec))
    return WINDLOGD_INSTALL_WEB_ROOT;
  return WINDLOGD_SOURCE_WEB_ROOT;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace windlog::daemon;
  std::vector<std::string> args(argv + 1, argv + argc);
  auto inv = parse_invocation(args, default_web_root());
  if (!inv) {
    std::cerr << "windlogd: " << inv.error().message << "\n";
    return 2;
  }
  // A replay file is read and checked before anything starts: a bad one is a usage error.
  std::shared_ptr<const ReplayData> replay;
  if (inv->config.device.replay.enabled() &&
      (inv->action == Action::kRun || inv->action == Action::kCheckConfig)) {
    auto loaded = load_replay(inv->config.device.replay, windlog::unix_time_ms());
    if (!loaded) {
      std::cerr << "windlogd: replay " << loaded.error() << "\n";
      return 2;
    }
    replay = std::move(*loaded);
  }
  switch (inv->action) {
    case Action::kHelp:
      std::cout << inv->help_text;
      return 0;
    case Action::kVersion:
      std::cout << kVersion << "\n";
      return 0;
    case Action::kCheckConfig:
      std::cout << "windlogd: configuration ok"
                << (inv->config.config_path.empty() ? std::string(" (no file)")
                                                    : " (" + inv->config.config_path + ")")
                << "\n";
      if (replay) std::cout << "windlogd: replay ok: " << describe_replay(*replay) << "\n";
      return 0;
    case Action::kRun:
      break;
  }
  // A peer that closes its socket must be an error on write, not the end of the daemon
  // (libmosquitto writes with write(2), without MSG_NOSIGNAL).
  std::signal(SIGPIPE, SIG_IGN);
  boost::asio::io_context io;
  App app(io, std::move(*inv), default_web_root(), std::move(replay));
  if (auto started = app.start(); !started) {
    log::error("daemon", "{}", started.error());
    return 1;
  }
  io.run();
  return 0;
}
