// windlog-loadgen: the streaming load test (docs/performance.md), run in its own process against a
// running windlogd. For each K in --clients it opens K subscribers (64x64 u+v at 60 fps by default)
// on one io_context, measures for --duration seconds after a --warmup, and records frames per
// second, latency (receipt - the frame's server_time_us), dropped frames, and the daemon's CPU
// (utime+stime over the window, /proc/PID/stat) and RSS (/proc/PID/status). --slow-test K runs
// K clients three times: without a slow reader, with client 0 not reading for a while, and
// without again, so the slow reader's effect on the others' p99 can be told from run-to-run noise.
// Prints a table on stderr and one JSON object on stdout (docs/performance.md).
// Exit 0 when in every phase every client subscribed and received valid frames (at least
// --expect-fps per second), else 1; 2 on bad usage.
#include <unistd.h>

#include <boost/program_options.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench/loadgen/phase_summary.hpp"
#include "bench/loadgen/proc_sampler.hpp"
#include "bench/loadgen/ws_clients.hpp"

namespace {

namespace po = boost::program_options;
using namespace windlog::loadgen;

constexpr double kPauseBetweenPhases_s = 1.0;  // let the daemon drop the previous clients

struct Args {
  PhaseOptions phase;
  std::vector<int> client_counts;
  int slow_test_clients = 0;
  SlowReader slow;
  pid_t daemon_pid = 0;
  double expect_fps = 0;  // healthy only if every normal client got at least this rate
};

std::vector<int> parse_counts(const std::string& text) {
  std::vector<int> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(std::stoi(item));
  return out;
}

nlohmann::json to_json(const PhaseSummary& s) {
  return {{"clients", s.clients},
          {"subscribed", s.subscribed},
          {"clients_with_errors", s.with_errors},
          {"first_error", s.first_error},
          {"fps_total", s.fps_total},
          {"fps_client_min", s.fps_client_min},
          {"fps_client_median", s.fps_client_median},
          {"latency_p50_ms", s.latency_p50_ms},
          {"latency_p99_ms", s.latency_p99_ms},
          {"latency_max_ms", s.latency_max_ms},
          {"seq_gap_frames", s.seq_gap_frames},
          {"dropped_reported", s.dropped_reported},
          {"bad_frames", s.bad_frames},
          {"slow_seq_gap_frames", s.slow_seq_gap_frames},
          {"slow_dropped_reported", s.slow_dropped_reported}};
}

struct Measured {
  PhaseSummary summary;
  nlohmann::json json;
  bool healthy = false;
};

Measured measure(const Args& args, int clients, bool slow) {
  PhaseOptions opt = args.phase;
  opt.clients = clients;
  if (slow) opt.slow = args.slow;
  std::optional<ProcSample> d0, d1;
  double self0 = 0, self1 = 0, wait0 = 0, wait1 = 0;
  WindowHooks hooks{[&] {
                      if (args.daemon_pid) d0 = sample_process(args.daemon_pid);
                      self0 = self_cpu_s();
                      wait0 = run_delay_s(getpid());
                    },
                    [&] {
                      if (args.daemon_pid) d1 = sample_process(args.daemon_pid);
                      self1 = self_cpu_s();
                      wait1 = run_delay_s(getpid());
                    }};
  Measured m;
  m.summary = summarize(run_phase(opt, hooks), opt.measure_s);
  m.json = to_json(m.summary);
  m.json["slow_reader"] = slow;
  m.json["measure_s"] = opt.measure_s;
  m.json["loadgen_cpu_cores"] = (self1 - self0) / opt.measure_s;
  // Runnable-but-waiting time per second: CPU the process wanted and did not get.
  m.json["loadgen_runqueue_wait_cores"] = (wait1 - wait0) / opt.measure_s;
  if (d0 && d1) {
    m.json["daemon_cpu_cores"] = (d1->cpu_s - d0->cpu_s) / opt.measure_s;
    m.json["daemon_runqueue_wait_cores"] = (d1->run_delay_s - d0->run_delay_s) / opt.measure_s;
    m.json["daemon_rss_mib"] = d1->rss_mib;
    m.json["daemon_hwm_mib"] = d1->hwm_mib;
  }
  m.healthy = m.summary.subscribed == clients && m.summary.bad_frames == 0 &&
              m.summary.fps_client_min > 0 && m.summary.fps_client_min >= args.expect_fps;
  const double daemon_cpu = m.json.value("daemon_cpu_cores", std::nan(""));
  const double daemon_wait = m.json.value("daemon_runqueue_wait_cores", std::nan(""));
  std::fprintf(
      stderr,
      "K=%4d%s fps/client min %6.2f median %6.2f total %8.1f  p50 %7.3f ms  p99 %8.3f ms"
      "  gaps %llu dropped %llu  daemon cpu %.3f (waiting %.3f) cores  loadgen cpu %.3f"
      "%s%s\n",
      clients, slow ? " (slow)" : "       ", m.summary.fps_client_min, m.summary.fps_client_median,
      m.summary.fps_total, m.summary.latency_p50_ms, m.summary.latency_p99_ms,
      static_cast<unsigned long long>(m.summary.seq_gap_frames),
      static_cast<unsigned long long>(m.summary.dropped_reported), daemon_cpu, daemon_wait,
      m.json["loadgen_cpu_cores"].get<double>(),
      m.summary.first_error.empty() ? "" : "  first error: ", m.summary.first_error.c_str());
  return m;
}

int parse_args(int argc, char** argv, Args& a) {
  std::string counts = "1,50,200", address = "127.0.0.1", encoding = "f32";
  int port = 8765, pid = 0;
  po::options_description desc("windlog-loadgen options");
  desc.add_options()("help,h", "this text")("address", po::value(&address)->default_value(address),
                                            "windlogd address (loopback)")(
      "port", po::value(&port)->default_value(port), "windlogd port")(
      "pid", po::value(&pid)->default_value(0), "windlogd's pid, for CPU and RSS (0: none)")(
      "clients", po::value(&counts)->default_value(counts), "comma-separated K per phase")(
      "warmup", po::value(&a.phase.warmup_s)->default_value(2.0), "seconds before measuring")(
      "duration", po::value(&a.phase.measure_s)->default_value(10.0), "measured seconds")(
      "nx", po::value(&a.phase.subscription.nx)->default_value(64), "grid columns")(
      "ny", po::value(&a.phase.subscription.ny)->default_value(64), "grid rows")(
      "rate", po::value(&a.phase.subscription.rate_hz)->default_value(60.0), "frames per second")(
      "encoding", po::value(&encoding)->default_value(encoding), "frame values: f32 or f16")(
      "slow-test", po::value(&a.slow_test_clients)->default_value(0),
      "K for the slow-reader test (0: skip)")(
      "slow-stop-after", po::value(&a.slow.stop_after_s)->default_value(3.0),
      "seconds into the phase when the slow client stops reading")(
      "slow-pause", po::value(&a.slow.stop_for_s)->default_value(6.0), "seconds it does not read")(
      "expect-fps", po::value(&a.expect_fps)->default_value(0.0),
      "exit 1 unless every normal client received at least this many frames per second");
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, desc), vm);
    po::notify(vm);
    a.client_counts = parse_counts(counts);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "windlog-loadgen: %s\n", e.what());
    return 2;
  }
  if (vm.count("help")) {
    std::cout << desc << '\n';
    return 0;
  }
  if (encoding != "f32" && encoding != "f16") {
    std::fprintf(stderr, "windlog-loadgen: --encoding is f32 or f16, not %s\n", encoding.c_str());
    return 2;
  }
  a.phase.subscription.f16 = encoding == "f16";
  // The slow reader must resume inside the phase, so its own losses are seen.
  const double latest_resume_s = a.phase.warmup_s + a.phase.measure_s - 1.0;
  if (a.slow.stop_after_s + a.slow.stop_for_s > latest_resume_s)
    a.slow.stop_for_s = std::max(0.0, latest_resume_s - a.slow.stop_after_s);
  a.phase.target.address = address;
  a.phase.target.port = static_cast<std::uint16_t>(port);
  a.daemon_pid = static_cast<pid_t>(pid);
  for (int k : a.client_counts)
    if (k < 1 || k > 4096) {
      std::fprintf(stderr, "windlog-loadgen: --clients values must be in [1, 4096]\n");
      return 2;
    }
  if (!(a.phase.measure_s > 0) || a.phase.measure_s > 600 || !(a.phase.warmup_s >= 0) ||
      a.phase.warmup_s > 60) {
    std::fprintf(stderr, "windlog-loadgen: --duration in (0, 600], --warmup in [0, 60]\n");
    return 2;
  }
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  if (const int rc = parse_args(argc, argv, args); rc >= 0) return rc;
  nlohmann::json out{{"tool", "windlog-loadgen"},
                     {"grid", {args.phase.subscription.nx, args.phase.subscription.ny}},
                     {"rate_hz", args.phase.subscription.rate_hz},
                     {"encoding", args.phase.subscription.f16 ? "f16" : "f32"},
                     {"warmup_s", args.phase.warmup_s},
                     {"measure_s", args.phase.measure_s}};
  if (args.daemon_pid) {
    if (const auto idle = sample_process(args.daemon_pid)) {
      out["daemon_idle_rss_mib"] = idle->rss_mib;
    } else {
      std::fprintf(stderr, "windlog-loadgen: cannot read /proc/%d\n", args.daemon_pid);
      return 1;
    }
  }
  bool healthy = true;
  int phases_run = 0;
  auto run = [&](int clients, bool slow) {
    if (phases_run++ > 0)
      std::this_thread::sleep_for(std::chrono::duration<double>(kPauseBetweenPhases_s));
    return measure(args, clients, slow);
  };
  out["phases"] = nlohmann::json::array();
  for (int k : args.client_counts) {
    auto m = run(k, false);
    healthy = healthy && m.healthy;
    out["phases"].push_back(std::move(m.json));
  }
  if (args.slow_test_clients > 0) {
    const int k = args.slow_test_clients;
    auto before = run(k, false);
    auto slow = run(k, true);
    auto after = run(k, false);
    const double base = 0.5 * (before.summary.latency_p99_ms + after.summary.latency_p99_ms);
    out["slow_test"] = {
        {"clients", k},
        {"slow_stop_after_s", args.slow.stop_after_s},
        {"slow_pause_s", args.slow.stop_for_s},
        {"baseline_before", before.json},
        {"with_slow_reader", slow.json},
        {"baseline_after", after.json},
        {"others_p99_change_pct", base > 0 ? 100.0 * (slow.summary.latency_p99_ms / base - 1) : 0},
        {"baseline_p99_spread_pct",
         base > 0
             ? 100.0 * std::abs(before.summary.latency_p99_ms - after.summary.latency_p99_ms) / base
             : 0}};
    healthy = healthy && before.healthy && slow.healthy && after.healthy;
  }
  std::cout << out.dump(1) << '\n';
  return healthy ? 0 : 1;
}
