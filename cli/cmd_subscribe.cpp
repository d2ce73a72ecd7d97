// windlog subscribe: a protocol v1 client of windlogd's /v1/stream (docs/protocol.md). Prints a
// summary line per frame and optionally appends the raw frames to a file. The only CLI file that
// includes Beast.
#include "common/net.hpp"

#include <sys/socket.h>

#include <atomic>
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "cli/commands.hpp"
#include "cli/pair_option.hpp"
#include "common/clock.hpp"
#include "protocol/client_message.hpp"
#include "protocol/field_frame.hpp"

namespace windlog::cli {

namespace {

namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = boost::asio::ip::tcp;
using nlohmann::json;

struct Url {
  std::string host, port, target;
};

std::optional<Url> parse_ws_url(const std::string& url) {
  constexpr std::string_view kScheme = "ws://";
  if (url.rfind(kScheme, 0) != 0) return std::nullopt;
  const std::string rest = url.substr(kScheme.size());
  const auto slash = rest.find('/');
  const std::string authority = rest.substr(0, slash);
  Url u;
  u.target = slash == std::string::npos ? "/v1/stream" : rest.substr(slash);
  if (!authority.empty() && authority.front() == '[') {
    const auto close = authority.find(']');
    if (close == std::string::npos) return std::nullopt;
    u.host = authority.substr(1, close - 1);
    u.port = close + 2 <= authority.size() ? authority.substr(close + 2) : "80";
  } else {
    const auto colon = authority.rfind(':');
    u.host = authority.substr(0, colon);
    u.port = colon == std::string::npos ? "80" : authority.substr(colon + 1);
  }
  if (u.host.empty() || u.port.empty()) return std::nullopt;
  return u;
}

// Closes the socket if no frame arrives for timeout_s, so a blocking read returns.
class Deadline {
 public:
  Deadline(int fd, double timeout_s)
      : fd_(fd),
        timeout_(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
            std::chrono::duration<double>(timeout_s))) {
    thread_ = std::thread([this] { run(); });
  }
  ~Deadline() {
    {
      std::lock_guard lock(mutex_);
      done_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  void reset() {
    std::lock_guard lock(mutex_);
    due_ = std::chrono::steady_clock::now() + timeout_;
  }
  bool fired() const { return fired_; }

 private:
  void run() {
    std::unique_lock lock(mutex_);
    due_ = std::chrono::steady_clock::now() + timeout_;
    while (!done_) {
      if (cv_.wait_until(lock, due_, [&] { return done_; })) return;
      if (std::chrono::steady_clock::now() >= due_) {
        fired_ = true;
        ::shutdown(fd_, SHUT_RDWR);
        return;
      }
    }
  }
  int fd_;
  std::chrono::steady_clock::duration timeout_;
  std::chrono::steady_clock::time_point due_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool done_ = false;
  std::atomic<bool> fired_{false};
  std::thread thread_;
};

struct Summary {
  double mean = 0, max = 0;
};

Summary summarise(const std::vector<float>& values) {
  Summary s;
  if (values.empty()) return s;
  double sum = 0;
  s.max = static_cast<double>(values.front());
  for (float x : values) {
    sum += static_cast<double>(x);
    s.max = std::max(s.max, static_cast<double>(x));
  }
  s.mean = sum / static_cast<double>(values.size());
  return s;
}

}  // namespace

int run_subscribe(const SubscribeOptions& opt) {
  const auto url = parse_ws_url(opt.url);
  if (!url) {
    std::cerr << "windlog subscribe: URL must look like ws://HOST:PORT/v1/stream\n";
    return kExitUsage;
  }
  const auto grid = parse_pair<int>(opt.grid);
  const auto spacing = parse_pair<double>(opt.spacing_m);
  // The ranges the server checks whatever its limits; the upper ones (max_nx ...) are its own,
  // and a subscribe beyond them comes back as bad_field, also exit 2.
  const bool grid_ok = grid && grid->first >= 1 && grid->second >= 1;
  const bool spacing_ok = spacing && std::isfinite(spacing->first) && spacing->first > 0 &&
                          std::isfinite(spacing->second) && spacing->second > 0;
  if (!grid_ok || !spacing_ok) {
    std::cerr << "windlog subscribe: --grid is NXxNY with NX, NY >= 1 (e.g. 16x16), --spacing "
                 "DX[xDY] in m, > 0; got --grid "
              << opt.grid << " --spacing " << opt.spacing_m << "\n";
    return kExitUsage;
  }
  protocol::SubscribeRequest sub;
  sub.grid = {grid->first, grid->second, spacing->first, spacing->second};
  sub.rate_hz = opt.rate_hz;
  sub.height_m = opt.height_m;
  if (!opt.components.empty()) {
    // Letters other than u and v are ignored; with neither, the server refuses the subscribe.
    sub.components = protocol::ComponentSet{opt.components.find('u') != std::string::npos,
                                            opt.components.find('v') != std::string::npos};
  }
  const auto encoding = protocol::parse_encoding(opt.encoding);
  if (!encoding) {
    std::cerr << "windlog subscribe: --encoding is f32 or f16, not " << opt.encoding << "\n";
    return kExitUsage;
  }
  sub.encoding = *encoding;
  if (opt.events) sub.channels = protocol::ChannelSet{.samples = false, .fits = true};
  if (!opt.token.empty()) sub.token = opt.token;

  std::ofstream out;
  if (!opt.out.empty()) {
    out.open(opt.out, std::ios::binary | std::ios::trunc);
    if (!out) {
      std::cerr << "windlog subscribe: cannot write " << opt.out << "\n";
      return kExitFailure;
    }
  }

  try {
    boost::asio::io_context io;
    tcp::resolver resolver(io);
    websocket::stream<tcp::socket> ws(io);
    const auto endpoints = resolver.resolve(url->host, url->port);
    boost::asio::connect(ws.next_layer(), endpoints);
    Deadline deadline(ws.next_layer().native_handle(), opt.timeout_s);
    ws.read_message_max(64 * 1024 * 1024);
    ws.handshake(url->host + ":" + url->port, url->target);
    ws.text(true);
    ws.write(boost::asio::buffer(protocol::subscribe_json(sub)));

    long frames = 0;
    beast::flat_buffer buffer;
    while (opt.count <= 0 || frames < opt.count) {
      buffer.clear();
      ws.read(buffer);
      if (ws.got_text()) {
        const std::string text = beast::buffers_to_string(buffer.data());
        const json msg = json::parse(text, nullptr, false);
        if (!msg.is_discarded() && msg.value("type", "") == "error") {
          std::cerr << "windlog subscribe: server error: " << text << "\n";
          // bad_field: the server refused one of our options (bad input); anything else
          // (unauthorized, limit, ...) is a failure of the run.
          return msg.value("code", "") == "bad_field" ? kExitUsage : kExitFailure;
        }
        if (opt.json) {
          std::cout << text << "\n";
        } else {
          std::cerr << "# " << text << "\n";
        }
        continue;
      }
      const auto* data = static_cast<const std::byte*>(buffer.data().data());
      const std::span<const std::byte> bytes(data, buffer.size());
      auto frame = protocol::decode_field_frame(bytes);
      if (!frame) {
        std::cerr << "windlog subscribe: bad frame: " << frame.error().message << "\n";
        return kExitFailure;
      }
      deadline.reset();
      ++frames;
      if (out)
        out.write(reinterpret_cast<const char*>(bytes.data()),
                  static_cast<std::streamsize>(bytes.size()));
      const auto& h = frame->header;
      const Summary u = summarise(frame->u), v = summarise(frame->v);
      const double latency_ms = static_cast<double>(unix_time_us() - h.server_time_us) / 1e3;
      if (opt.json) {
        std::cout << json{{"type", "frame_summary"},
                          {"seq", h.seq},
                          {"t", h.field_time_s},
                          {"nx", h.nx},
                          {"ny", h.ny},
                          {"mean_speed_ms", h.mean_speed_ms},
                          {"u_mean", u.mean},
                          {"u_max", u.max},
                          {"v_mean", v.mean},
                          {"v_max", v.max},
                          {"flags", h.flags},
                          {"encoding", protocol::encoding_name(h.encoding)},
                          {"latency_ms", latency_ms}}
                         .dump()
                  << "\n";
      } else {
        std::printf("seq=%llu t=%.4f u_mean=%.3f u_max=%.3f v_mean=%.3f v_max=%.3f\n",
                    static_cast<unsigned long long>(h.seq), h.field_time_s, u.mean, u.max, v.mean,
                    v.max);
      }
      std::fflush(stdout);
    }
    beast::error_code ec;
    ws.close(websocket::close_code::normal, ec);
    return kExitOk;
  } catch (const beast::system_error& e) {
    std::cerr << "windlog subscribe: " << e.code().message() << "\n";
    return kExitFailure;
  }
}

}  // namespace windlog::cli
