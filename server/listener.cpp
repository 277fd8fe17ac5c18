#include "listener.h"

#include <boost/asio/strand.hpp>
#include <boost/beast/core/bind_handler.hpp>

#include "http_session.h"
#include "log.h"

namespace sss::server {

namespace beast = boost::beast;

Listener::Listener(net::io_context& ioc, ServerContext& ctx)
    : ioc_(ioc), ctx_(ctx), acceptor_(net::make_strand(ioc)) {}

bool Listener::open(const tcp::endpoint& endpoint, beast::error_code& ec) {
  acceptor_.open(endpoint.protocol(), ec);
  if (ec) return false;
  acceptor_.set_option(net::socket_base::reuse_address(true), ec);
  if (ec) return false;
  acceptor_.bind(endpoint, ec);
  if (ec) return false;
  acceptor_.listen(net::socket_base::max_listen_connections, ec);
  return !ec;
}

tcp::endpoint Listener::localEndpoint() const {
  beast::error_code ec;
  return acceptor_.local_endpoint(ec);
}

void Listener::run() { do_accept(); }

void Listener::stop() {
  net::post(acceptor_.get_executor(), [self = shared_from_this()] {
    beast::error_code ec;
    self->acceptor_.close(ec);
  });
}

void Listener::do_accept() {
  // Each new connection gets its own strand.
  acceptor_.async_accept(net::make_strand(ioc_),
                         beast::bind_front_handler(&Listener::on_accept, shared_from_this()));
}

void Listener::on_accept(beast::error_code ec, tcp::socket socket) {
  if (ec == net::error::operation_aborted || !acceptor_.is_open()) return;  // stop()
  if (ec) {
    // EMFILE and friends: log and keep accepting; one bad accept must not end the service.
    log(LogLevel::Warn, "accept: ", ec.message());
  } else {
    // Frames and small control messages must leave at once: with Nagle's algorithm and the
    // peer's delayed ACK each update-to-frame round trip gained about 45 ms.
    beast::error_code nodelayError;
    socket.set_option(tcp::no_delay(true), nodelayError);
    if (nodelayError) log(LogLevel::Warn, "TCP_NODELAY: ", nodelayError.message());
    // --max-connections-per-ip: the slot lives as long as the connection (HTTP, then
    // WebSocket); an address over the limit gets a 429 on this connection and nothing more.
    ConnectionLimiter::Slot slot;
    bool admitted = true;
    if (ctx_.connections) {
      beast::error_code epError;
      const auto remote = socket.remote_endpoint(epError);
      slot = ctx_.connections->acquire(epError ? std::string("?") : remote.address().to_string());
      admitted = slot != nullptr;
      if (!admitted) {
        ctx_.metrics.connectionsRejected.inc();
        log(LogLevel::Debug, "connection from ", remote.address().to_string(),
            " refused: --max-connections-per-ip");
      }
    }
    auto transport = ctx_.tls ? tlsTransport(std::move(socket), *ctx_.tls) : plainTransport(std::move(socket));
    std::make_shared<HttpSession>(std::move(transport), ctx_, std::move(slot), admitted)->run();
  }
  do_accept();
}

}  // namespace sss::server
