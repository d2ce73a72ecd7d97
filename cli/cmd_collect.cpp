// windlog collect: a subscriber that archives every windlogd station it hears on an MQTT broker
// into one central database (docs/cli.md). This file is the process around the archive: options,
// the broker connection, signals and the summary; what a message becomes is collect_archive.cpp.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/collect_archive.hpp"
#include "cli/commands.hpp"
#include "cli/store_cli.hpp"
#include "common/clock.hpp"
#include "mqtt/subscriber.hpp"
#include "mqtt/topic.hpp"

namespace windlog::cli {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

// run_for() in slices this long, so that the loop flushes on time and sees a stop flag.
constexpr milliseconds kRunSlice{200};
// Samples reach the database at least this often (at most this much is lost on a SIGKILL).
constexpr milliseconds kFlushEvery{1000};

// What the signal handler reaches: a lock-free atomic pointer and a flag, both safe to touch in
// a handler; Subscriber::stop() only stores an atomic and writes an eventfd.
std::atomic<mqtt::Subscriber*> g_subscriber{nullptr};
volatile std::sig_atomic_t g_stop_requested = 0;
static_assert(std::atomic<mqtt::Subscriber*>::is_always_lock_free);

void on_stop_signal(int) {
  g_stop_requested = 1;
  if (mqtt::Subscriber* s = g_subscriber.load()) s->stop();
}

void install_signal_handlers() {
  std::signal(SIGPIPE, SIG_IGN);  // a broker that hangs up must not kill the process
  struct sigaction sa {};
  sa.sa_handler = &on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

std::string default_client_id() {
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0 || host[0] == '\0') return "windlog-collect";
  return std::string("windlog-collect-") + host;
}

// The filters to subscribe to, in order: each given filter, preceded by its ".../state"
// companion when it ends in "/sample"; each filter once. The error names the bad filter.
Expected<std::vector<std::string>, std::string> subscription_filters(
    const std::vector<std::string>& topics) {
  std::vector<std::string> filters;
  auto add = [&](const std::string& f) {
    if (std::find(filters.begin(), filters.end(), f) == filters.end()) filters.push_back(f);
  };
  const std::string sample_suffix = std::string("/") + mqtt::kSampleTopic;
  for (const auto& t : topics) {
    if (auto ok = mqtt::check_topic_filter(t); !ok) {
      return unexpected("--topics '" + t + "': " + ok.error());
    }
    if (t.size() > sample_suffix.size() && t.ends_with(sample_suffix)) {
      add(t.substr(0, t.size() - sample_suffix.size() + 1) + mqtt::kStateTopic);
    }
    add(t);
  }
  if (filters.empty()) return unexpected(std::string("--topics: no filter given"));
  return filters;
}

// The client options from the command line; the error is a usage error.
Expected<mqtt::ClientOptions, std::string> client_options(const CollectOptions& opt) {
  mqtt::ClientOptions o;
  WINDLOG_TRY(mqtt::apply_broker_access({opt.broker, opt.username, opt.password_file, opt.ca_file},
                                        {"--broker", "--username", "--password-file", "--ca-file"},
                                        o));
  o.client_id = opt.client_id ? *opt.client_id : default_client_id();
  if (o.client_id.empty()) {
    return unexpected(std::string("--client-id: a persistent session needs a client id"));
  }
  // The broker keeps this client's subscriptions and its QoS 1 messages while it is away.
  o.clean_session = false;
  o.qos = opt.qos;
  return o;
}

void print_summary(const CollectCounters& c, std::uint64_t connects, bool json) {
  if (json) {
    print_json({{"stations", c.stations},
                {"sessions", c.sessions},
                {"samples", c.samples},
                {"duplicates", c.duplicates},
                {"not_json", c.not_json},
                {"foreign", c.foreign},
                {"malformed", c.malformed},
                {"ignored", c.ignored},
                {"buffer_dropped", c.buffer_dropped},
                {"refused", c.refused},
                {"connects", connects}});
    return;
  }
  std::printf("%8s %8s %10s %10s %8s %8s %9s %8s %14s %8s %8s\n", "stations", "sessions", "samples",
              "duplicates", "not_json", "foreign", "malformed", "ignored", "buffer_dropped",
              "refused", "connects");
  auto u = [](std::uint64_t v) { return static_cast<unsigned long long>(v); };
  std::printf("%8llu %8llu %10llu %10llu %8llu %8llu %9llu %8llu %14llu %8llu %8llu\n",
              u(c.stations), u(c.sessions), u(c.samples), u(c.duplicates), u(c.not_json),
              u(c.foreign), u(c.malformed), u(c.ignored), u(c.buffer_dropped), u(c.refused),
              u(connects));
}

void log_line(const std::string& line) {
  std::fprintf(stderr, "windlog collect: %s\n", line.c_str());
}

}  // namespace

int run_collect(const CollectOptions& opt) {
  auto options = client_options(opt);
  if (!options) {
    log_line(options.error());
    return kExitUsage;
  }
  auto filters = subscription_filters(opt.topics);
  if (!filters) {
    log_line(filters.error());
    return kExitUsage;
  }
  if (!(opt.duration_s >= 0)) {
    log_line("--duration must be >= 0 s");
    return kExitUsage;
  }

  // Made before the store is opened, so that options it refuses leave the database alone.
  auto subscriber = mqtt::Subscriber::create(*options, *filters,
                                             [](mqtt::LogLevel level, const std::string& text) {
                                               if (level <= mqtt::LogLevel::kNotice) log_line(text);
                                             });
  if (!subscriber) {
    log_line(subscriber.error());
    return kExitUsage;
  }
  std::string list;
  for (const auto& f : *filters) list += (list.empty() ? "" : ", ") + f;
  log_line("subscribing to " + list + " on " + mqtt::to_string(options->url) + " as " +
           options->client_id + " (qos " + std::to_string(options->qos) + ")");
  auto db = store::Store::open(opt.db);
  if (!db) return report_store_error("collect", db.error());
  // collect records like the daemon: sessions a killed collect left open are closed first.
  auto recovered = db->recover_open_sessions(unix_time_ms());
  if (!recovered) return report_store_error("collect", recovered.error());
  if (!recovered->empty()) {
    log_line("closed " + std::to_string(recovered->size()) +
             " session(s) left open by an earlier writer of " + opt.db);
  }

  install_signal_handlers();
  g_subscriber.store(subscriber->get());
  if (g_stop_requested) (*subscriber)->stop();  // a signal that came before the store above

  CollectArchive archive(*db, mqtt::to_string(options->url), &log_line);
  const mqtt::MessageFn on_message = [&](const mqtt::ReceivedMessage& m) {
    archive.on_message(m.topic, m.payload);
  };
  const auto started = Clock::now();
  // Beyond a century a duration is as good as none (and would overflow the clock).
  const bool bounded = opt.duration_s > 0 && opt.duration_s < 3.2e9;
  const auto deadline = bounded ? started + std::chrono::duration_cast<Clock::duration>(
                                                std::chrono::duration<double>(opt.duration_s))
                                : Clock::time_point::max();
  auto next_flush = started + kFlushEvery;
  while (!g_stop_requested && Clock::now() < deadline) {
    const auto slice = std::min<Clock::duration>(kRunSlice, deadline - Clock::now());
    (*subscriber)->run_for(std::chrono::duration_cast<milliseconds>(slice), on_message);
    if (Clock::now() >= next_flush) {
      archive.flush();
      next_flush = Clock::now() + kFlushEvery;
    }
  }

  // Disconnect first: what the broker has not handed over yet stays queued for the next run.
  const std::uint64_t connects = (*subscriber)->status().connects;
  g_subscriber.store(nullptr);
  subscriber->reset();
  const bool committed = archive.close_all();
  print_summary(archive.counters(), connects, opt.json);
  if (!committed) {
    log_line("some samples could not be committed to " + opt.db);
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace windlog::cli
