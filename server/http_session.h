// One HTTP/1.1 connection: reads a request (header and body limits, timeouts), answers it
// through the pure request handler, or hands the socket to a WebSocketSession on an upgrade
// of /ws. One request at a time (no pipelining queue): a render request simply holds the
// connection until its image is ready, which bounds what one client can make us hold.
#pragma once

#include <array>
#include <memory>
#include <optional>

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include "server_context.h"

namespace sss::server {

namespace beast = boost::beast;
namespace net = boost::asio;
using tcp = net::ip::tcp;

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  static constexpr size_t kHeaderLimit = 8 * 1024;
  static constexpr std::chrono::seconds kTimeout{30};
  static constexpr std::chrono::seconds kLinger{2};
  static constexpr size_t kMaxDrainBytes = 1 << 20;

  HttpSession(tcp::socket&& socket, ServerContext& ctx);
  ~HttpSession();
  void run();

 private:
  void do_read();
  void on_read(beast::error_code ec, std::size_t bytes);
  void do_upgrade(Request req);
  void do_render(Request req, RenderRequest render, std::string route);
  void send(Response res, const std::string& route);
  void on_write(bool close, beast::error_code ec, std::size_t bytes);
  void do_close();
  void do_drain();
  void endRequest();

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  ServerContext& ctx_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::shared_ptr<Response> res_;  // alive until its write completes
  bool inRequest_ = false;         // counted in ctx_.httpInFlight
  std::array<char, 4096> drain_;
  size_t drained_ = 0;
};

}  // namespace sss::server
