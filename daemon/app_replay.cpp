// App's side of --replay: ingest reads the replay, which waits while a window is being fitted
// (so that at any --speed every window the live daemon would fit is fitted, in order), and its
// end either leaves the daemon serving or, with --exit-at-end, shuts it down as SIGTERM does.
#include "daemon/app.hpp"
#include "daemon/log.hpp"

namespace windlog::daemon {

void App::attach_replay() {
  if (config_.device.port != IngestOptions{}.port) {
    log::notice("ingest", "--replay: device.port {} is not read", config_.device.port);
  }
  ingest_->use_replay(
      replay_, [this] { return refitter_ && refitter_->busy(); }, [this] { on_replay_end(); });
}

void App::on_replay_end() {
  if (stopping_) return;
  const bool exit_at_end = config_.device.replay.exit_at_end;
  log::notice("ingest", "replay of {} finished: {} samples, {} refits{}", replay_->path,
              counters_.samples, counters_.refits,
              exit_at_end ? "; exiting (--exit-at-end)" : "; still serving");
  if (exit_at_end) shutdown();
}

}  // namespace windlog::daemon
