#include "daemon/server/ws_session.hpp"

#include <boost/asio/buffer.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/core/buffers_to_string.hpp>
#include <boost/beast/websocket.hpp>

#include "common/clock.hpp"
#include "daemon/log.hpp"
#include "daemon/server/url.hpp"
#include "protocol/field_frame.hpp"
#include "protocol/server_message.hpp"

namespace windlog::daemon::server {

namespace beast = boost::beast;
namespace websocket = beast::websocket;
using Clock = std::chrono::steady_clock;

namespace {
constexpr auto kDropReportInterval = std::chrono::seconds(1);

bool quiet(const beast::error_code& ec) {
  return ec == websocket::error::closed || ec == boost::asio::error::operation_aborted ||
         ec == boost::asio::error::eof || ec == beast::error::timeout ||
         ec == boost::asio::error::connection_reset || ec == boost::asio::error::broken_pipe;
}
}  // namespace

WsSession::WsSession(boost::asio::ip::tcp::socket&& socket, ConnectionSlot slot, bool authorized)
    : ws_(std::move(socket)),
      slot_(std::move(slot)),
      ctx_(slot_.context()),
      frames_(static_cast<std::size_t>(ctx_.options.limits.queue_frames)),
      authorized_(authorized) {
  ++ctx_.open_ws;
}

WsSession::~WsSession() {
  --ctx_.open_ws;
  if (registered_) ctx_.hub.remove_client(this);
}

void WsSession::run(const beast::http::request<beast::http::string_body>& request) {
  // Beast's suggested server timeouts: 30 s handshake, idle pings, so half-open peers go away.
  ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
  ws_.set_option(websocket::stream_base::decorator(
      [](websocket::response_type& res) { res.set(beast::http::field::server, "windlogd"); }));
  ws_.read_message_max(ctx_.options.hard_message_bytes);
  // One WebSocket frame per message: Beast's default fragments at 4 KiB, which turned each
  // 32 KiB frame into 9 writes (9 syscalls, 9 segments and 9 reader wake-ups).
  ws_.auto_fragment(false);
  ws_.async_accept(request,
                   [self = shared_from_this()](beast::error_code ec) { self->on_accept(ec); });
}

void WsSession::on_accept(beast::error_code ec) {
  if (ec) {
    if (!quiet(ec)) log::debug("server", "websocket handshake failed: {}", ec.message());
    return;
  }
  if (ctx_.stopping) return;
  open_ = true;
  ++ctx_.counters.ws_sessions;
  send_json(ctx_.hooks.hello_json());
  if (ctx_.open_ws > ctx_.options.limits.max_clients) {
    ++ctx_.counters.ws_refused;
    send_json(protocol::error_json(
        {protocol::ErrorCode::kLimit, "",
         "server full: max_clients = " + std::to_string(ctx_.options.limits.max_clients)}));
    close(websocket::close_code::try_again_later, "server full");
    return;
  }
  if (authorized_) {
    ctx_.hub.add_client(shared_from_this());
    registered_ = true;
  }
  do_read();
}

void WsSession::stop() {
  boost::asio::post(ws_.get_executor(), [self = shared_from_this()] {
    if (self->open_) self->close(websocket::close_code::going_away, "server shutdown");
  });
}

void WsSession::do_read() {
  ws_.async_read(buffer_, with_memory(handler_memory_, [self = shared_from_this()](
                                                           beast::error_code ec, std::size_t n) {
                   self->on_read(ec, n);
                 }));
}

void WsSession::on_read(beast::error_code ec, std::size_t) {
  if (ec) {
    if (ec == websocket::error::message_too_big) {
      log::info("server", "client message over {} bytes; closing", ctx_.options.hard_message_bytes);
    } else if (!quiet(ec)) {
      log::debug("server", "websocket read: {}", ec.message());
    }
    open_ = false;
    if (registered_) {
      ctx_.hub.remove_client(this);
      registered_ = false;
    }
    return;
  }
  if (ctx_.stopping) return;
  if (!ws_.got_text()) {
    ++ctx_.counters.client_errors;
    send_json(protocol::error_json({protocol::ErrorCode::kBadMessage, "",
                                    "binary messages are not accepted; send JSON text"}));
  } else {
    handle_text(beast::buffers_to_string(buffer_.data()));
  }
  buffer_.consume(buffer_.size());
  if (open_) do_read();
}

void WsSession::handle_text(std::string_view text) {
  auto msg =
      protocol::parse_client_message(text, ctx_.options.limits, ctx_.options.default_height_m);
  if (!msg) {
    ++ctx_.counters.client_errors;
    send_json(protocol::error_json(msg.error()));
    return;
  }
  if (auto* sub = std::get_if<protocol::SubscribeMsg>(&*msg)) {
    if (!authorized_) {
      if (sub->sub.token && tokens_equal(*sub->sub.token, ctx_.options.token)) {
        authorized_ = true;
      } else {
        ++ctx_.counters.client_errors;
        send_json(protocol::error_json(
            {protocol::ErrorCode::kUnauthorized, "token", "a valid token is required"}));
        if (++auth_failures_ >= ctx_.options.max_auth_failures) {
          close(websocket::close_code::policy_error, "unauthorized");
        }
        return;
      }
    }
    ctx_.hub.subscribe(shared_from_this(), sub->sub);
    registered_ = true;
    const auto key = group_key(sub->sub);
    const std::size_t bytes = protocol::field_frame_bytes(static_cast<std::uint16_t>(key.grid.nx),
                                                          static_cast<std::uint16_t>(key.grid.ny),
                                                          key.components, key.encoding);
    size_send_buffer(bytes);
    send_json(protocol::subscribed_json(sub->sub, bytes));
  } else if (std::holds_alternative<protocol::UnsubscribeMsg>(*msg)) {
    ctx_.hub.unsubscribe(this);
    frames_.clear();
    send_json(protocol::unsubscribed_json());
  } else if (const auto* ping = std::get_if<protocol::PingMsg>(&*msg)) {
    send_json(protocol::pong_json(ping->id_json, unix_time_us()));
  }
}

void WsSession::size_send_buffer(std::size_t frame_bytes) {
  const int frames = ctx_.options.send_buffer_frames;
  if (frames <= 0) return;
  // Linux doubles the value for its bookkeeping and keeps a floor of a few KiB; JSON messages
  // are small next to a frame.
  const auto bytes = static_cast<int>(
      std::min<std::size_t>(frame_bytes * static_cast<std::size_t>(frames), std::size_t{64} << 20));
  boost::system::error_code ec;
  ws_.next_layer().set_option(boost::asio::socket_base::send_buffer_size(bytes), ec);
  if (ec) log::debug("server", "SO_SNDBUF {}: {}", bytes, ec.message());
}

void WsSession::send_json(std::string json) {
  deliver_text(std::make_shared<const std::string>(std::move(json)));
}

void WsSession::deliver_text(const SharedText& text) {
  if (!open_) return;
  if (texts_.size() >= ctx_.options.max_text_backlog) {
    // The hub may be iterating: close from a fresh handler.
    boost::asio::post(ws_.get_executor(), [self = shared_from_this()] {
      self->close(websocket::close_code::policy_error, "too slow: JSON backlog", true);
    });
    open_ = false;
    return;
  }
  texts_.push_back(text);
  maybe_write();
}

void WsSession::deliver_frame(const SharedFrame& frame) {
  if (!open_) return;
  if (frames_.push(frame)) {
    ++dropped_total_;
    ++dropped_unreported_;
    ++ctx_.counters.frames_dropped;
  }
  report_drops(false);
  maybe_write();
}

void WsSession::report_drops(bool force) {
  if (dropped_unreported_ == 0) return;
  const auto now = Clock::now();
  if (!force && now - last_drop_report_ < kDropReportInterval) return;
  last_drop_report_ = now;
  texts_.push_back(std::make_shared<const std::string>(
      protocol::dropped_event_json(dropped_unreported_, dropped_total_)));
  dropped_unreported_ = 0;
}

void WsSession::maybe_write() {
  if (!std::holds_alternative<std::monostate>(in_flight_)) return;
  auto done = [this] {
    return with_memory(handler_memory_,
                       [self = shared_from_this()](beast::error_code ec, std::size_t n) {
                         self->on_write(ec, n);
                       });
  };
  if (!texts_.empty()) {
    in_flight_ = std::move(texts_.front());
    texts_.pop_front();
    const std::string& text = *std::get<SharedText>(in_flight_);
    ws_.text(true);
    ws_.async_write(boost::asio::buffer(text), done());
  } else if (close_pending_) {
    close_pending_ = false;
    ws_.async_close(close_reason_, [self = shared_from_this()](beast::error_code) {});
  } else if (open_ && !frames_.empty()) {
    // The group's shared buffer itself is written: no per-client copy.
    in_flight_ = frames_.pop();
    const auto& frame = *std::get<SharedFrame>(in_flight_);
    ws_.binary(true);
    ws_.async_write(boost::asio::buffer(frame.data(), frame.size()), done());
  }
}

void WsSession::on_write(beast::error_code ec, std::size_t) {
  in_flight_ = std::monostate{};
  if (ec) {
    if (!quiet(ec)) log::debug("server", "websocket write: {}", ec.message());
    open_ = false;
    texts_.clear();
    frames_.clear();
    return;
  }
  maybe_write();
}

void WsSession::close(websocket::close_code code, const char* reason, bool discard_texts) {
  open_ = false;
  frames_.clear();
  if (discard_texts) texts_.clear();
  if (registered_) {
    ctx_.hub.remove_client(this);
    registered_ = false;
  }
  close_reason_ = websocket::close_reason(code, reason);
  close_pending_ = true;
  maybe_write();
}

}  // namespace windlog::daemon::server
