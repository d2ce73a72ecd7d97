#include "drivers/serial/transport.hpp"

#include "common/net.hpp"

#include <sys/ioctl.h>

#include <algorithm>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/serial_port.hpp>
#include <boost/asio/steady_timer.hpp>
#include <cerrno>
#include <vector>

#include "common/clock.hpp"
#include "drivers/lutron/parser.hpp"

namespace windlog::serial {

namespace asio = boost::asio;

std::string_view status_name(StatusKind kind) {
  switch (kind) {
    case StatusKind::kConnected:
      return "connected";
    case StatusKind::kDisconnected:
      return "disconnected";
    case StatusKind::kSilent:
      return "silent";
    case StatusKind::kReconnecting:
      return "reconnecting";
  }
  return "unknown";
}

class SerialTransport::Impl : public std::enable_shared_from_this<Impl> {
 public:
  Impl(asio::io_context& io, TransportOptions options, ReadingSink on_reading, StatusSink on_status,
       EpochClock clock)
      : io_(io),
        options_(std::move(options)),
        on_reading_(std::move(on_reading)),
        on_status_(std::move(on_status)),
        clock_(std::move(clock)),
        port_(io),
        reconnect_timer_(io),
        silence_timer_(io),
        buffer_(std::max<std::size_t>(options_.read_chunk_bytes, 1)),
        backoff_(options_.reconnect_initial) {
    if (!clock_) {
      clock_ = [] { return unix_time_ms(); };
    }
  }

  void start() {
    if (started_) return;
    started_ = true;
    asio::post(io_, [self = shared_from_this()] { self->try_open(); });
  }

  void stop() {
    stopped_ = true;
    reconnect_timer_.cancel();
    silence_timer_.cancel();
    boost::system::error_code ignored;
    port_.close(ignored);
    connected_ = false;
  }

  bool connected() const { return connected_; }
  lutron::FrameCounters frame_counters() const { return parser_.counters(); }
  TransportCounters counters() const { return counters_; }
  const TransportOptions& options() const { return options_; }

 private:
  void status(StatusKind kind, std::string detail) {
    if (stopped_ || !on_status_) return;
    on_status_(StatusEvent{kind, clock_(), std::move(detail)});
  }

  void try_open() {
    if (stopped_) return;
    boost::system::error_code ec;
    port_.open(options_.path, ec);
    if (!ec) configure(ec);
    if (ec) {
      boost::system::error_code ignored;
      port_.close(ignored);
      ++counters_.open_failures;
      if (!reported_down_) {
        reported_down_ = true;
        status(StatusKind::kDisconnected, "open " + options_.path + ": " + ec.message());
      }
      schedule_reconnect();
      return;
    }
    connected_ = true;
    reported_down_ = false;
    reported_reconnecting_ = false;
    silent_ = false;
    ++counters_.connects;
    status(StatusKind::kConnected, options_.path);
    arm_silence();
    read();
  }

  void configure(boost::system::error_code& ec) {
    using sp = asio::serial_port_base;
    port_.set_option(sp::baud_rate(options_.baud), ec);
    if (!ec) port_.set_option(sp::character_size(8), ec);
    if (!ec) port_.set_option(sp::parity(sp::parity::none), ec);
    if (!ec) port_.set_option(sp::stop_bits(sp::stop_bits::one), ec);
    if (!ec) port_.set_option(sp::flow_control(sp::flow_control::none), ec);
    if (ec) return;
    // The meter's interface is powered from DTR. A pty has no modem lines (ENOTTY/EINVAL).
    int dtr = TIOCM_DTR;
    if (::ioctl(port_.native_handle(), TIOCMBIS, &dtr) != 0 && errno != ENOTTY && errno != EINVAL) {
      ec = boost::system::error_code(errno, boost::system::system_category());
    }
  }

  void schedule_reconnect() {
    if (stopped_) return;
    if (!reported_reconnecting_) {
      reported_reconnecting_ = true;
      status(StatusKind::kReconnecting,
             "next open of " + options_.path + " in " + std::to_string(backoff_.count()) +
                 " ms (backoff up to " + std::to_string(options_.reconnect_max.count()) + " ms)");
      if (stopped_) return;  // the sink may stop us
    }
    reconnect_timer_.expires_after(backoff_);
    backoff_ = std::min(backoff_ * 2, options_.reconnect_max);
    reconnect_timer_.async_wait([self = shared_from_this()](const boost::system::error_code& e) {
      if (!e) self->try_open();
    });
  }

  void arm_silence() {
    if (stopped_) return;
    silence_timer_.expires_after(options_.silence_timeout);
    silence_timer_.async_wait([self = shared_from_this()](const boost::system::error_code& e) {
      if (e || self->stopped_ || !self->connected_) return;
      if (!self->silent_) {
        self->silent_ = true;
        self->status(
            StatusKind::kSilent,
            "no valid frame for " + std::to_string(self->options_.silence_timeout.count()) + " ms");
      }
      self->arm_silence();
    });
  }

  void read() {
    port_.async_read_some(asio::buffer(buffer_),
                          [self = shared_from_this()](const boost::system::error_code& ec,
                                                      std::size_t n) { self->on_read(ec, n); });
  }

  void on_read(const boost::system::error_code& ec, std::size_t n) {
    if (stopped_) return;
    if (n > 0) {
      counters_.bytes_read += n;
      const std::int64_t t_ms = clock_();
      parser_.feed(std::span<const std::uint8_t>(buffer_.data(), n),
                   [&](const lutron::Reading& r) { deliver(t_ms, r); });
      if (stopped_) return;  // a sink may stop us
    }
    if (ec) {
      disconnect(ec == asio::error::eof ? std::string("end of file") : ec.message());
      return;
    }
    read();
  }

  void deliver(std::int64_t t_ms, const lutron::Reading& r) {
    if (stopped_) return;  // the sink stopped us earlier in this chunk
    backoff_ = options_.reconnect_initial;
    if (silent_) {
      silent_ = false;
      status(StatusKind::kConnected, "frames resumed");
    }
    arm_silence();
    if (on_reading_) on_reading_(TimedReading{t_ms, r}, parser_.counters());
  }

  void disconnect(std::string reason) {
    boost::system::error_code ignored;
    port_.close(ignored);
    silence_timer_.cancel();
    parser_.finish();
    connected_ = false;
    reported_down_ = true;
    ++counters_.disconnects;
    status(StatusKind::kDisconnected, std::move(reason));
    schedule_reconnect();
  }

  asio::io_context& io_;
  TransportOptions options_;
  ReadingSink on_reading_;
  StatusSink on_status_;
  EpochClock clock_;
  asio::serial_port port_;
  asio::steady_timer reconnect_timer_;
  asio::steady_timer silence_timer_;
  std::vector<std::uint8_t> buffer_;
  std::chrono::milliseconds backoff_;
  lutron::FrameParser parser_;
  TransportCounters counters_;
  bool started_ = false;
  bool stopped_ = false;
  bool connected_ = false;
  bool silent_ = false;
  bool reported_down_ = false;
  bool reported_reconnecting_ = false;
};

SerialTransport::SerialTransport(asio::io_context& io, TransportOptions options,
                                 ReadingSink on_reading, StatusSink on_status, EpochClock clock)
    : impl_(std::make_shared<Impl>(io, std::move(options), std::move(on_reading),
                                   std::move(on_status), std::move(clock))) {}

SerialTransport::~SerialTransport() {
  impl_->stop();
}
void SerialTransport::start() {
  impl_->start();
}
void SerialTransport::stop() {
  impl_->stop();
}
bool SerialTransport::connected() const {
  return impl_->connected();
}
lutron::FrameCounters SerialTransport::frame_counters() const {
  return impl_->frame_counters();
}
TransportCounters SerialTransport::counters() const {
  return impl_->counters();
}
const TransportOptions& SerialTransport::options() const {
  return impl_->options();
}

}  // namespace windlog::serial
