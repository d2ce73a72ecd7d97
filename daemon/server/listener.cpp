#include "daemon/server/listener.hpp"

#include <boost/asio/strand.hpp>

#include "daemon/log.hpp"
#include "daemon/server/http_session.hpp"

namespace windlog::daemon::server {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

Listener::Listener(asio::io_context& io, std::shared_ptr<ServerContext> ctx)
    : io_(io), acceptor_(io), ctx_(std::move(ctx)) {}

Expected<void, std::string> Listener::open(const tcp::endpoint& endpoint) {
  boost::system::error_code ec;
  auto fail = [&](const char* what) {
    return unexpected(std::string(what) + " " + endpoint.address().to_string() + ":" +
                      std::to_string(endpoint.port()) + ": " + ec.message());
  };
  acceptor_.open(endpoint.protocol(), ec);
  if (ec) return fail("open");
  acceptor_.set_option(asio::socket_base::reuse_address(true), ec);
  if (ec) return fail("set_option");
  acceptor_.bind(endpoint, ec);
  if (ec) return fail("bind");
  acceptor_.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) return fail("listen");
  return {};
}

tcp::endpoint Listener::local_endpoint() const {
  boost::system::error_code ec;
  return acceptor_.local_endpoint(ec);
}

void Listener::run() {
  do_accept();
}

void Listener::stop() {
  boost::system::error_code ec;
  acceptor_.close(ec);
}

void Listener::do_accept() {
  acceptor_.async_accept(io_, [self = shared_from_this()](boost::system::error_code ec,
                                                          tcp::socket socket) {
    if (ec == asio::error::operation_aborted || !self->acceptor_.is_open()) return;
    if (ec) {
      // EMFILE and friends: log and keep accepting; the next attempt may succeed.
      log::warning("server", "accept: {}", ec.message());
    } else if (self->ctx_->open_connections >= self->ctx_->options.max_connections) {
      ++self->ctx_->counters.connections_refused;
      boost::system::error_code ignored;
      socket.close(ignored);
    } else {
      ++self->ctx_->counters.connections_accepted;
      boost::system::error_code ignored;
      socket.set_option(tcp::no_delay(true), ignored);
      auto session = std::make_shared<HttpSession>(std::move(socket), ConnectionSlot(self->ctx_));
      self->ctx_->track(session);
      session->run();
    }
    self->do_accept();
  });
}

}  // namespace windlog::daemon::server
