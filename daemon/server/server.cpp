#include "daemon/server/server.hpp"

#include <boost/asio/ip/address.hpp>

#include "daemon/server/listener.hpp"

namespace windlog::daemon::server {

Server::Server(boost::asio::io_context& io, FrameSource& source, ServerHooks& hooks,
               ServerOptions options, std::filesystem::path web_root)
    : io_(io),
      ctx_(std::make_shared<ServerContext>(io, source, hooks, std::move(options),
                                           std::move(web_root))) {}

Server::~Server() {
  stop();
}

Expected<void, std::string> Server::start(const std::string& address, std::uint16_t port) {
  boost::system::error_code ec;
  const std::string bare = address == "localhost" ? "127.0.0.1" : address;
  const auto ip = boost::asio::ip::make_address(bare, ec);
  if (ec) return unexpected("bad listen address " + address + ": " + ec.message());
  listener_ = std::make_shared<Listener>(io_, ctx_);
  auto opened = listener_->open({ip, port});
  if (!opened) return opened;
  listener_->run();
  return {};
}

void Server::stop() {
  if (ctx_->stopping) return;
  ctx_->stopping = true;
  if (listener_) listener_->stop();
  for (auto& weak : ctx_->sessions) {
    if (auto s = weak.lock()) s->stop();
  }
  ctx_->sessions.clear();
  ctx_->hub.stop();
}

std::uint16_t Server::port() const {
  return listener_ ? listener_->local_endpoint().port() : 0;
}

}  // namespace windlog::daemon::server
