// The only translation unit of the load generator that includes Beast (a heavy header).
#include "bench/loadgen/ws_clients.hpp"

#include "common/net.hpp"

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>

#include "bench/loadgen/frame_header.hpp"
#include "common/clock.hpp"
#include "protocol/client_message.hpp"

namespace windlog::loadgen {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

std::chrono::nanoseconds seconds(double s) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
}

std::string subscribe_message(const Subscription& s) {
  protocol::SubscribeRequest r;
  r.grid = {s.nx, s.ny, s.dx_m, s.dy_m};
  r.rate_hz = s.rate_hz;
  r.components = protocol::ComponentSet{s.u, s.v};
  if (s.f16) r.encoding = protocol::FrameEncoding::kF16;
  return protocol::subscribe_json(r);
}

std::size_t expected_frame_bytes(const Subscription& s) {
  return 64 + std::size_t{s.f16 ? 2u : 4u} * static_cast<std::size_t>(s.nx * s.ny) *
                  ((s.u ? 1u : 0u) + (s.v ? 1u : 0u));
}

// The measurement window, shared by every client of a phase.
struct Window {
  Clock::time_point start, end;
  bool contains(Clock::time_point t) const { return t >= start && t < end; }
};

class Client : public std::enable_shared_from_this<Client> {
 public:
  Client(asio::io_context& io, const PhaseOptions& opt, const Window& window, bool slow,
         ClientResult& result)
      : ws_(io),
        pause_(io),
        opt_(opt),
        window_(window),
        slow_(slow),
        result_(result),
        subscribe_(subscribe_message(opt.subscription)),
        frame_bytes_(expected_frame_bytes(opt.subscription)) {
    result_.slow = slow;
  }

  void start(Clock::time_point phase_start) {
    phase_start_ = phase_start;
    const tcp::endpoint endpoint(asio::ip::make_address(opt_.target.address), opt_.target.port);
    auto& socket = beast::get_lowest_layer(ws_).socket();
    beast::error_code ec;
    socket.open(endpoint.protocol(), ec);
    if (ec) return fail(ec, "open");
    if (slow_ && opt_.slow)
      socket.set_option(asio::socket_base::receive_buffer_size(opt_.slow->receive_buffer_bytes),
                        ec);
    beast::get_lowest_layer(ws_).expires_after(seconds(opt_.connect_timeout_s));
    beast::get_lowest_layer(ws_).async_connect(
        endpoint, [self = shared_from_this()](beast::error_code e) { self->on_connect(e); });
  }

  void stop() {
    stopped_ = true;
    pause_.cancel();
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
    beast::get_lowest_layer(ws_).close();
  }

 private:
  void on_connect(beast::error_code ec) {
    if (ec) return fail(ec, "connect");
    // The handshake keeps the connect deadline; after it, no deadline (a frame stream).
    ws_.async_handshake(
        opt_.target.address + ":" + std::to_string(opt_.target.port), opt_.target.path,
        [self = shared_from_this()](beast::error_code e) { self->on_handshake(e); });
  }

  void on_handshake(beast::error_code ec) {
    if (ec) return fail(ec, "handshake");
    beast::get_lowest_layer(ws_).expires_never();
    ws_.text(true);
    ws_.async_write(asio::buffer(subscribe_),
                    [self = shared_from_this()](beast::error_code e, std::size_t) {
                      if (e) return self->fail(e, "subscribe");
                    });
    read();
  }

  void read() {
    if (stopped_) return;
    if (slow_ && opt_.slow && !paused_once_ &&
        Clock::now() >= phase_start_ + seconds(opt_.slow->stop_after_s)) {
      paused_once_ = true;
      pause_.expires_after(seconds(opt_.slow->stop_for_s));
      pause_.async_wait([self = shared_from_this()](beast::error_code e) {
        if (!e) self->read();
      });
      return;
    }
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code e, std::size_t) {
      self->on_read(e);
    });
  }

  void on_read(beast::error_code ec) {
    if (ec) return fail(ec, "read");
    const auto now = Clock::now();
    const bool counted = window_.contains(now);
    const auto data = buffer_.cdata();
    if (ws_.got_binary()) {
      on_frame({static_cast<const std::byte*>(data.data()), data.size()}, counted);
    } else {
      on_text({static_cast<const char*>(data.data()), data.size()}, counted);
    }
    buffer_.consume(buffer_.size());
    read();
  }

  void on_frame(std::span<const std::byte> bytes, bool counted) {
    const std::int64_t now_us = unix_time_us();
    ++result_.frames_total;
    const auto frame = parse_frame(bytes);
    if (!frame || bytes.size() != frame_bytes_) {
      ++result_.bad_frames;
      return;
    }
    const std::uint64_t gap =
        have_seq_ && frame->seq > last_seq_ + 1 ? frame->seq - last_seq_ - 1 : 0;
    result_.seq_gap_frames_total += gap;
    if (counted) {
      ++result_.frames;
      result_.latency_us.push_back(static_cast<std::int32_t>(now_us - frame->server_time_us));
      result_.seq_gap_frames += gap;
    }
    have_seq_ = true;
    last_seq_ = frame->seq;
  }

  void on_text(std::string_view text, bool counted) {
    const auto j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (!j.is_object()) return note("server sent a text message that is not a JSON object");
    const std::string type = j.value("type", "");
    if (type == "subscribed") {
      if (j.value("frame_bytes", std::size_t{0}) != frame_bytes_)
        return note("subscribed.frame_bytes differs from the protocol's size");
      result_.subscribed = true;
    } else if (type == "error") {
      note("server error: " + j.value("code", std::string("?")) + ": " +
           j.value("message", std::string()));
    } else if (type == "event" && j.value("event", "") == "dropped") {
      const auto dropped = j.value("dropped", std::uint64_t{0});
      result_.dropped_reported_total += dropped;
      if (counted) result_.dropped_reported += dropped;
    }
  }

  void note(std::string what) {
    if (result_.error.empty()) result_.error = std::move(what);
  }

  void fail(beast::error_code ec, const char* what) {
    if (stopped_) return;  // errors caused by stop() are the normal end of a phase
    note(std::string(what) + ": " + ec.message());
  }

  websocket::stream<beast::tcp_stream> ws_;
  asio::steady_timer pause_;
  beast::flat_buffer buffer_;
  const PhaseOptions& opt_;
  const Window& window_;
  const bool slow_;
  ClientResult& result_;
  const std::string subscribe_;
  const std::size_t frame_bytes_;
  Clock::time_point phase_start_{};
  bool stopped_ = false, paused_once_ = false, have_seq_ = false;
  std::uint64_t last_seq_ = 0;
};

}  // namespace

std::vector<ClientResult> run_phase(const PhaseOptions& options, const WindowHooks& hooks) {
  asio::io_context io(1);
  std::vector<ClientResult> results(static_cast<std::size_t>(std::max(options.clients, 0)));
  const auto phase_start = Clock::now();
  const Window window{phase_start + seconds(options.warmup_s),
                      phase_start + seconds(options.warmup_s + options.measure_s)};
  std::vector<std::shared_ptr<Client>> clients;
  for (std::size_t i = 0; i < results.size(); ++i) {
    clients.push_back(
        std::make_shared<Client>(io, options, window, i == 0 && options.slow, results[i]));
    clients.back()->start(phase_start);
  }
  asio::steady_timer start_timer(io), end_timer(io);
  start_timer.expires_at(window.start);
  start_timer.async_wait([&](beast::error_code ec) {
    if (!ec && hooks.on_start) hooks.on_start();
  });
  end_timer.expires_at(window.end);
  end_timer.async_wait([&](beast::error_code) {
    if (hooks.on_end) hooks.on_end();
    for (auto& c : clients) c->stop();
  });
  // Bounded even if a handler misbehaves: the window plus a grace period, then stop outright.
  io.run_for(seconds(options.warmup_s + options.measure_s + options.connect_timeout_s + 5.0));
  io.stop();
  return results;
}

}  // namespace windlog::loadgen
