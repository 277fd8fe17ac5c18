#include "transport.h"

#include <type_traits>

#include <boost/asio/post.hpp>
#include <boost/beast/ssl.hpp>
#include <boost/beast/websocket/ssl.hpp>

namespace sss::server {
namespace {

using TlsStream = beast::ssl_stream<beast::tcp_stream>;
template <class Stream>
constexpr bool kTls = std::is_same_v<Stream, TlsStream>;

template <class Stream>
class WsOver final : public WsTransport {
 public:
  explicit WsOver(Stream&& stream) : ws_(std::move(stream)) {}
  net::any_io_executor executor() override { return ws_.get_executor(); }
  beast::tcp_stream& tcp() override { return beast::get_lowest_layer(ws_); }
  void configure(const websocket::stream_base::timeout& timeouts,
                 websocket::stream_base::decorator decorator, std::size_t readMessageMax) override {
    ws_.set_option(timeouts);
    ws_.set_option(std::move(decorator));
    ws_.read_message_max(readMessageMax);
  }
  void accept(const Request& upgrade, DoneHandler done) override {
    ws_.async_accept(upgrade, std::move(done));
  }
  void readSome(beast::flat_buffer& buffer, std::size_t limit, IoHandler done) override {
    ws_.async_read_some(buffer, limit, std::move(done));
  }
  bool gotBinary() const override { return ws_.got_binary(); }
  bool isMessageDone() const override { return ws_.is_message_done(); }
  void write(net::const_buffer bytes, bool binary, IoHandler done) override {
    ws_.binary(binary);
    ws_.async_write(bytes, std::move(done));
  }
  void close(const websocket::close_reason& reason, DoneHandler done) override {
    ws_.async_close(reason, std::move(done));
  }

 private:
  websocket::stream<Stream> ws_;
};

template <class Stream>
class HttpOver final : public HttpTransport {
 public:
  template <class... Args>
  explicit HttpOver(Args&&... args) : stream_(std::forward<Args>(args)...) {}
  net::any_io_executor executor() override { return stream_.get_executor(); }
  beast::tcp_stream& tcp() override { return beast::get_lowest_layer(stream_); }
  bool secure() const override { return kTls<Stream>; }
  void handshake(DoneHandler done) override {
    if constexpr (kTls<Stream>)
      stream_.async_handshake(net::ssl::stream_base::server, std::move(done));
    else
      net::post(stream_.get_executor(), [done = std::move(done)] { done({}); });
  }
  void readSome(net::mutable_buffer buffer, IoHandler done) override {
    stream_.async_read_some(buffer, std::move(done));
  }
  void read(beast::flat_buffer& buffer, http::request_parser<http::string_body>& parser,
            IoHandler done) override {
    http::async_read(stream_, buffer, parser, std::move(done));
  }
  void readHeader(beast::flat_buffer& buffer, http::request_parser<http::string_body>& parser,
                  IoHandler done) override {
    http::async_read_header(stream_, buffer, parser, std::move(done));
  }
  void writeContinue(unsigned version, IoHandler done) override {
    auto cont = std::make_shared<http::response<http::empty_body>>(http::status::continue_, version);
    http::async_write(stream_, *cont, [cont, done = std::move(done)](beast::error_code ec, std::size_t n) {
      done(ec, n);
    });
  }
  void write(Response& response, IoHandler done) override {
    http::async_write(stream_, response, std::move(done));
  }
  void shutdown(DoneHandler done) override {
    if constexpr (kTls<Stream>) {
      stream_.async_shutdown(std::move(done));
    } else {
      beast::error_code ec;
      stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
      net::post(stream_.get_executor(), [done = std::move(done), ec] { done(ec); });
    }
  }
  std::unique_ptr<WsTransport> toWebSocket() override {
    return std::make_unique<WsOver<Stream>>(std::move(stream_));
  }

 private:
  Stream stream_;
};

}  // namespace

std::unique_ptr<HttpTransport> plainTransport(tcp::socket&& socket) {
  return std::make_unique<HttpOver<beast::tcp_stream>>(std::move(socket));
}

std::unique_ptr<HttpTransport> tlsTransport(tcp::socket&& socket, net::ssl::context& tls) {
  return std::make_unique<HttpOver<TlsStream>>(std::move(socket), tls);
}

}  // namespace sss::server
