// mqtt_fleet: the client side of scripts/bench-mqtt, through the daemon's own MQTT classes.
//
//   mqtt_fleet listen  --url URL [--filter F]... --warmup-s W --duration-s D [--broker-pid PID]
//                      [--heard-file PATH]
//     Subscribes (windlog/# by default) and counts what a fleet of windlogd publishes over D
//     seconds after W of warm-up: messages and bytes per topic level, and per station the
//     samples heard and their t_ms range (scripts/bench-mqtt compares it with each SQLite).
//   mqtt_fleet latency --url URL --publishers P --rate-hz R --qos Q --warmup-s W --duration-s D
//                      [--max-outstanding N] [--payload-bytes B] [--broker-pid PID]
//     P in-process mqtt::Publisher instances (the daemon's class) publish timestamped payloads
//     at R messages/s each (R = 0: unpaced, at most N = 200 between publish() and receipt); one
//     mqtt::Subscriber records receive - send on the steady clock of this one process, so the
//     latency needs no synchronised clocks. The daemon's t_ms cannot serve: in frames mode it
//     is synthetic.
// Both: --qos, --max-inflight, --queue-messages, --reconnect-max-s set the ClientOptions.
// Each prints one JSON line on stdout. Loopback brokers only; every wait is bounded.

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "mqtt/publisher.hpp"
#include "mqtt/subscriber.hpp"
#include "mqtt/url.hpp"

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;
namespace mqtt = windlog::mqtt;

struct Args {
  std::string mode;
  std::map<std::string, std::string> values;
  std::vector<std::string> filters;

  double number(const std::string& key, double fallback) const {
    auto it = values.find(key);
    return it == values.end() ? fallback : std::stod(it->second);
  }
};

// CPU seconds (user + system) of a process from /proc/<pid>/stat; 0 if it cannot be read.
double process_cpu_s(long pid) {
  if (pid <= 0) return 0;
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // The command name may hold spaces: the fields resume after the LAST ')'.
  const auto close = stat.rfind(')');
  if (close == std::string::npos) return 0;
  std::istringstream fields(stat.substr(close + 1));
  std::string skip;
  for (int field = 3; field <= 13; ++field) fields >> skip;
  unsigned long long utime_ticks = 0, stime_ticks = 0;
  fields >> utime_ticks >> stime_ticks;
  return static_cast<double>(utime_ticks + stime_ticks) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

double self_cpu_s() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

// The integer after `key` in text (e.g. "\"t_ms\":"), or -1. A scan, not a JSON parse: the
// listener must stay cheap beside 20 daemons and a broker on 2 cores.
std::int64_t integer_after(std::string_view text, std::string_view key) {
  const auto at = text.find(key);
  if (at == std::string_view::npos) return -1;
  std::int64_t v = -1;
  const char* first = text.data() + at + key.size();
  std::from_chars(first, text.data() + text.size(), v);
  return v;
}

mqtt::ClientOptions client(const Args& a, const std::string& id) {
  mqtt::ClientOptions o;
  auto url = mqtt::parse_broker_url(a.values.contains("url") ? a.values.at("url") : "");
  if (!url) throw std::runtime_error(url.error());
  o.url = *url;
  o.client_id = id;
  o.qos = static_cast<int>(a.number("qos", 1));
  o.queue_messages = static_cast<int>(a.number("queue-messages", 1000));
  o.max_inflight = static_cast<int>(a.number("max-inflight", 20));
  o.reconnect_max_s = a.number("reconnect-max-s", 30);  // small: back at once after an outage
  return o;
}

mqtt::LogFn quiet_log() {
  return [](mqtt::LogLevel l, const std::string& text) {
    if (l <= mqtt::LogLevel::kWarning) std::fprintf(stderr, "mqtt_fleet: %s\n", text.c_str());
  };
}

// Runs sub until it is connected (and has sent its SUBSCRIBEs), at most timeout, handing
// what arrives meanwhile (retained messages) to on_message.
bool await_connected(mqtt::Subscriber& sub, std::chrono::milliseconds timeout,
                     const mqtt::MessageFn& on_message) {
  const auto until = Clock::now() + timeout;
  while (!sub.status().connected && Clock::now() < until) {
    sub.run_for(std::chrono::milliseconds(50), on_message);
  }
  // One more step so that the SUBACK is in before anything counted is published.
  sub.run_for(std::chrono::milliseconds(200), on_message);
  return sub.status().connected;
}
void ignore(const mqtt::ReceivedMessage&) {}

constexpr const char* kSysPublish = "$SYS/broker/publish/messages/";

struct LevelCount {
  std::uint64_t messages = 0, payload_bytes = 0, topic_bytes = 0;
};
struct StationCount {
  std::uint64_t samples = 0;
  std::vector<std::int64_t> t_ms;  // every sample heard, for distinct counts
};

int listen(const Args& a) {
  std::vector<std::string> filters =
      a.filters.empty() ? std::vector<std::string>{"windlog/#"} : a.filters;
  // The broker's own counters (mosquitto, with sys_interval set): whether it dropped messages
  // for a subscriber that fell behind (max_queued_messages), which no client counter shows.
  for (const char* c : {"dropped", "received", "sent"}) {
    filters.push_back(std::string(kSysPublish) + c);
  }
  std::map<std::string, std::int64_t> sys;  // $SYS/broker/publish/messages/<c> -> latest value
  const auto on_sys = [&sys](const mqtt::ReceivedMessage& m) {
    if (!m.topic.starts_with(kSysPublish)) return false;
    std::int64_t v = 0;
    std::from_chars(m.payload.data(), m.payload.data() + m.payload.size(), v);
    sys[std::string(m.topic.substr(std::string_view(kSysPublish).size()))] = v;
    return true;
  };
  const mqtt::MessageFn sys_only = [&](const mqtt::ReceivedMessage& m) { on_sys(m); };
  auto sub = mqtt::Subscriber::create(client(a, "mqtt-fleet-listen-" + std::to_string(getpid())),
                                      filters, quiet_log());
  if (!sub) throw std::runtime_error(sub.error());
  // $SYS values are retained and sent again only when they change: keep the first ones.
  if (!await_connected(**sub, std::chrono::seconds(10), sys_only)) {
    throw std::runtime_error("no connection to the broker");
  }
  const auto warmup = std::chrono::milliseconds(static_cast<int>(a.number("warmup-s", 5) * 1e3));
  const auto duration =
      std::chrono::milliseconds(static_cast<int>(a.number("duration-s", 20) * 1e3));
  (*sub)->run_for(warmup, sys_only);
  const auto sys_at_start = sys;

  const long broker_pid = static_cast<long>(a.number("broker-pid", 0));
  std::map<std::string, LevelCount> levels;
  std::map<std::string, StationCount> stations;
  std::uint64_t retained_skipped = 0;
  const double broker_cpu0_s = process_cpu_s(broker_pid), self_cpu0_s = self_cpu_s();
  const auto t0 = Clock::now();
  (*sub)->run_for(duration, [&](const mqtt::ReceivedMessage& m) {
    if (on_sys(m)) return;
    // A retained message flagged as such is stored state replayed on (re)subscribe, not traffic.
    if (m.retained) {
      ++retained_skipped;
      return;
    }
    const auto last = m.topic.rfind('/');
    const std::string level(last == std::string_view::npos ? m.topic : m.topic.substr(last + 1));
    LevelCount& c = levels[level];
    ++c.messages;
    c.payload_bytes += m.payload.size();
    c.topic_bytes += m.topic.size();
    if (level != "sample") return;
    const auto first = m.topic.find('/');
    StationCount& s = stations[std::string(m.topic.substr(first + 1, last - first - 1))];
    ++s.samples;
    s.t_ms.push_back(integer_after(m.payload, "\"t_ms\":"));
  });
  const double window_s = std::chrono::duration<double>(Clock::now() - t0).count();
  const double broker_cpu_s = process_cpu_s(broker_pid) - broker_cpu0_s;
  // One more $SYS interval (1 s in scripts/bench-mqtt), for counters that cover the window.
  (*sub)->run_for(std::chrono::milliseconds(1500), sys_only);
  json broker = json::object();
  for (const auto& [counter, value] : sys) {
    auto before = sys_at_start.find(counter);
    if (before != sys_at_start.end()) broker[counter] = value - before->second;
  }

  json out{{"mode", "listen"}, {"filters", filters}, {"window_s", window_s}};
  std::uint64_t total = 0, total_bytes = 0;
  json by_level = json::object();
  for (const auto& [level, c] : levels) {
    total += c.messages;
    total_bytes += c.payload_bytes + c.topic_bytes;
    by_level[level] = {
        {"messages", c.messages},
        {"messages_per_s", c.messages / window_s},
        {"payload_bytes_mean", c.messages ? double(c.payload_bytes) / c.messages : 0},
        {"topic_bytes_mean", c.messages ? double(c.topic_bytes) / c.messages : 0}};
  }
  json per_station = json::object();
  // --heard-file: "station t_ms" per distinct sample heard, to locate gaps against the SQLite.
  std::ofstream heard_file;
  if (a.values.contains("heard-file")) heard_file.open(a.values.at("heard-file"));
  for (auto& [name, s] : stations) {
    std::sort(s.t_ms.begin(), s.t_ms.end());
    const auto distinct = std::unique(s.t_ms.begin(), s.t_ms.end()) - s.t_ms.begin();
    for (auto t = s.t_ms.begin(); heard_file && t != s.t_ms.begin() + distinct; ++t) {
      heard_file << name << ' ' << *t << '\n';
    }
    per_station[name] = {{"samples", s.samples},
                         {"distinct", distinct},
                         {"t_ms_min", s.t_ms.front()},
                         {"t_ms_max", s.t_ms[distinct - 1]}};
  }
  out["messages"] = total;
  out["messages_per_s"] = total / window_s;
  out["payload_and_topic_bytes_per_s"] = total_bytes / window_s;
  out["levels"] = by_level;
  out["stations"] = per_station;
  out["retained_skipped"] = retained_skipped;
  // Publish messages over about the window ($SYS/broker/publish/messages/*, deltas).
  out["broker_publish_messages"] = broker;
  out["broker_cpu_pct"] = broker_pid > 0 ? json(100 * broker_cpu_s / window_s) : json();
  out["listener_cpu_pct"] = 100 * (self_cpu_s() - self_cpu0_s) / window_s;
  std::cout << out.dump() << std::endl;
  return 0;
}

// Payload: "<sent_ns> <publisher> <seq> " then padding to payload_bytes (default: the size of
// a real .../sample payload), so that the broker moves messages of the daemon's size.
std::string latency_payload(std::int64_t sent_ns, int pub, std::uint64_t seq, std::size_t bytes) {
  std::string p = std::to_string(sent_ns) + " " + std::to_string(pub) + " " + std::to_string(seq);
  p.resize(std::max(bytes, p.size() + 1), ' ');  // the space after seq ends its number
  return p;
}

double quantile_ms(const std::vector<std::int64_t>& sorted_ns, double q) {
  if (sorted_ns.empty()) return 0;
  const auto i = static_cast<std::size_t>(q * static_cast<double>(sorted_ns.size() - 1) + 0.5);
  return static_cast<double>(sorted_ns[std::min(i, sorted_ns.size() - 1)]) * 1e-6;
}

int latency(const Args& a) {
  const int publishers = static_cast<int>(a.number("publishers", 1));
  const double rate_hz = a.number("rate-hz", 50);  // per publisher; 0: as fast as they drain
  const auto payload_bytes = static_cast<std::size_t>(a.number("payload-bytes", 135));
  const double warmup_s = a.number("warmup-s", 2), duration_s = a.number("duration-s", 10);
  const long broker_pid = static_cast<long>(a.number("broker-pid", 0));
  const std::string tag = std::to_string(getpid());
  const std::string topic_root = "bench/" + tag + "/";

  auto sub =
      mqtt::Subscriber::create(client(a, "mqtt-fleet-sub-" + tag), {topic_root + "#"}, quiet_log());
  if (!sub) throw std::runtime_error(sub.error());
  if (!await_connected(**sub, std::chrono::seconds(10), ignore)) {
    throw std::runtime_error("no connection to the broker");
  }
  std::vector<std::unique_ptr<mqtt::Publisher>> pubs;
  std::vector<std::string> topics;
  for (int i = 0; i < publishers; ++i) {
    auto p = mqtt::Publisher::start(client(a, "mqtt-fleet-pub-" + tag + "-" + std::to_string(i)),
                                    quiet_log());
    if (!p) throw std::runtime_error(p.error());
    pubs.push_back(std::move(*p));
    topics.push_back(topic_root + std::to_string(i) + "/sample");
  }
  const auto connect_until = Clock::now() + std::chrono::seconds(10);
  auto all_connected = [&] {
    return std::all_of(pubs.begin(), pubs.end(), [](auto& p) { return p->status().connected; });
  };
  while (!all_connected() && Clock::now() < connect_until) {
    (*sub)->run_for(std::chrono::milliseconds(50), ignore);
  }
  if (!all_connected()) throw std::runtime_error("publishers did not connect within 10 s");

  const std::int64_t start_ns = steady_ns();
  const std::int64_t window_from_ns = start_ns + static_cast<std::int64_t>(warmup_s * 1e9);
  const std::int64_t window_to_ns = window_from_ns + static_cast<std::int64_t>(duration_s * 1e9);
  const auto max_outstanding = static_cast<std::uint64_t>(a.number("max-outstanding", 200));
  std::atomic<std::uint64_t> sent_in_window{0}, sent_total{0}, received_total{0};
  std::atomic<bool> pacer_done{false};
  // One thread paces all publishers: message k goes to publisher k % P at start + k / (P * R),
  // so the publishers' messages interleave evenly instead of arriving in bursts of P.
  std::thread pacer([&] {
    std::vector<std::uint64_t> seq(pubs.size(), 0);
    for (std::uint64_t k = 0;; ++k) {
      const auto i = static_cast<std::size_t>(k % pubs.size());
      if (rate_hz > 0) {
        const auto due = Clock::time_point(std::chrono::nanoseconds(
            start_ns + static_cast<std::int64_t>(static_cast<double>(k) * 1e9 /
                                                 (rate_hz * static_cast<double>(pubs.size())))));
        std::this_thread::sleep_until(due);
      } else {
        // Unpaced, closed loop: at most max_outstanding messages between publish() and the
        // subscriber. An open-loop flood would only measure the broker's queue for a slow
        // subscriber (mosquitto drops beyond max_queued_messages, 1000 by default), not what
        // the path carries. The latency here is queueing behind that window, by construction.
        while (sent_total - received_total >= max_outstanding && steady_ns() < window_to_ns) {
          std::this_thread::sleep_for(std::chrono::microseconds(50));
        }
      }
      const std::int64_t now_ns = steady_ns();
      if (now_ns >= window_to_ns) break;
      if (now_ns >= window_from_ns) ++sent_in_window;
      ++sent_total;
      pubs[i]->publish(topics[i],
                       latency_payload(now_ns, static_cast<int>(i), seq[i]++, payload_bytes));
    }
    pacer_done = true;
  });

  std::vector<std::int64_t> latencies_ns;
  std::vector<std::vector<bool>> seen(pubs.size());
  std::uint64_t duplicates = 0, received_in_window = 0;
  const auto on_message = [&](const mqtt::ReceivedMessage& m) {
    const std::int64_t now_ns = steady_ns();
    std::int64_t sent_ns = 0;
    long long pub = 0, seq = 0;
    const char* p = m.payload.data();
    const char* end = p + m.payload.size();
    auto r = std::from_chars(p, end, sent_ns);
    r = std::from_chars(r.ptr + 1, end, pub);
    std::from_chars(r.ptr + 1, end, seq);
    if (pub < 0 || pub >= static_cast<long long>(seen.size()) || seq < 0) return;
    auto& s = seen[static_cast<std::size_t>(pub)];
    if (s.size() <= static_cast<std::size_t>(seq)) s.resize(static_cast<std::size_t>(seq) + 1024);
    if (s[static_cast<std::size_t>(seq)]) {
      ++duplicates;  // QoS 1 is at least once: a resend after a lost acknowledgement
      return;
    }
    s[static_cast<std::size_t>(seq)] = true;
    ++received_total;
    if (sent_ns < window_from_ns || sent_ns >= window_to_ns) return;
    ++received_in_window;
    latencies_ns.push_back(now_ns - sent_ns);
  };
  const double broker_cpu0_s = process_cpu_s(broker_pid);
  const double self_cpu0_s = self_cpu_s();
  while (!pacer_done) (*sub)->run_for(std::chrono::milliseconds(100), on_message);
  pacer.join();
  const double broker_cpu_s = process_cpu_s(broker_pid) - broker_cpu0_s;
  const double self_cpu_s_used = self_cpu_s() - self_cpu0_s;
  // Late messages: up to 5 s more, until everything sent in the window is in.
  const auto drain_until = Clock::now() + std::chrono::seconds(5);
  while (received_in_window < sent_in_window && Clock::now() < drain_until) {
    (*sub)->run_for(std::chrono::milliseconds(100), on_message);
  }
  // In parallel: at QoS 0 each stop() waits out its whole drain (the in-flight map the
  // max_inflight note in scripts/bench-mqtt describes never empties), 20 x 0.5 s in a row.
  {
    std::vector<std::jthread> stopping;
    for (auto& p : pubs) stopping.emplace_back([&p] { p->stop(std::chrono::milliseconds(500)); });
  }
  std::uint64_t dropped = 0;
  for (auto& p : pubs) dropped += p->status().dropped;

  std::sort(latencies_ns.begin(), latencies_ns.end());
  const double elapsed_s = static_cast<double>(steady_ns() - start_ns) * 1e-9;
  json out{{"mode", "latency"},
           {"qos", static_cast<int>(a.number("qos", 1))},
           {"publishers", publishers},
           {"rate_hz_per_publisher", rate_hz > 0 ? json(rate_hz) : json("max")},
           {"payload_bytes", payload_bytes},
           {"max_inflight", pubs.empty() ? 0 : pubs[0]->options().max_inflight},
           {"max_outstanding", rate_hz > 0 ? json() : json(max_outstanding)},
           {"window_s", duration_s},
           {"sent", sent_in_window.load()},
           {"received", received_in_window},
           {"lost", sent_in_window.load() - std::min(sent_in_window.load(), received_in_window)},
           {"duplicates", duplicates},
           {"publisher_dropped", dropped},
           {"sent_per_s", static_cast<double>(sent_in_window.load()) / duration_s},
           {"received_per_s", static_cast<double>(received_in_window) / duration_s},
           {"latency_ms",
            {{"median", quantile_ms(latencies_ns, 0.5)},
             {"p90", quantile_ms(latencies_ns, 0.9)},
             {"p99", quantile_ms(latencies_ns, 0.99)},
             {"max", latencies_ns.empty() ? 0 : latencies_ns.back() * 1e-6}}},
           // Over warm-up and window together (the pacer's whole run), not the window alone.
           {"broker_cpu_pct", broker_pid > 0 ? json(100 * broker_cpu_s / elapsed_s) : json()},
           {"client_cpu_pct", 100 * self_cpu_s_used / elapsed_s}};
  std::cout << out.dump() << std::endl;
  return 0;
}

Args parse(int argc, char** argv) {
  Args a;
  if (argc < 2) throw std::runtime_error("usage: mqtt_fleet listen|latency --key value ...");
  a.mode = argv[1];
  for (int i = 2; i < argc; i += 2) {
    const std::string key = argv[i];
    if (!key.starts_with("--") || i + 1 >= argc) throw std::runtime_error("expected --key value");
    if (key == "--filter") a.filters.push_back(argv[i + 1]);
    a.values[key.substr(2)] = argv[i + 1];
  }
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGPIPE, SIG_IGN);  // the mqtt classes' contract (libmosquitto writes with write(2))
  try {
    const Args a = parse(argc, argv);
    if (a.mode == "listen") return listen(a);
    if (a.mode == "latency") return latency(a);
    throw std::runtime_error("unknown mode " + a.mode + " (listen | latency)");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mqtt_fleet: %s\n", e.what());
    return 1;
  }
}
