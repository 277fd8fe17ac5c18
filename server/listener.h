// Accepts TCP connections and starts an HttpSession on each, every connection on its own
// strand (so a session's handlers never run concurrently, without locks).
#pragma once

#include <memory>

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/beast/core/error.hpp>

#include "server_context.h"

namespace sss::server {

namespace net = boost::asio;
using tcp = net::ip::tcp;

class Listener : public std::enable_shared_from_this<Listener> {
 public:
  Listener(net::io_context& ioc, ServerContext& ctx);

  // Opens, binds and listens; false (with the reason in `ec`) when the address is unusable.
  bool open(const tcp::endpoint& endpoint, boost::beast::error_code& ec);
  tcp::endpoint localEndpoint() const;
  void run();
  // Stops accepting (posted onto the acceptor's strand: safe from any thread).
  void stop();

 private:
  void do_accept();
  void on_accept(boost::beast::error_code ec, tcp::socket socket);

  net::io_context& ioc_;
  ServerContext& ctx_;
  tcp::acceptor acceptor_;
};

}  // namespace sss::server
