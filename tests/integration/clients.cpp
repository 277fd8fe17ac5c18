#include "clients.h"

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <sstream>

namespace sss::test {

namespace net = boost::asio;
using tcp = net::ip::tcp;

WsClient::~WsClient() { close(); }

template <class Start>
beast::error_code WsClient::run(Start start, std::chrono::milliseconds timeout) {
  bool done = false;
  beast::error_code result;
  start([&](beast::error_code ec, auto&&...) {
    done = true;
    result = ec;
  });
  ioc_.restart();
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done && std::chrono::steady_clock::now() < deadline)
    ioc_.run_one_until(deadline);
  if (!done) {
    // Timed out: cancel and let the operation finish with operation_aborted.
    beast::get_lowest_layer(*ws_).cancel();
    ioc_.restart();
    while (!done) ioc_.run_one();
    return beast::error::timeout;
  }
  return result;
}

bool WsClient::connect(std::string path, int receiveBuffer) {
  ws_.emplace(ioc_);
  auto& sock = beast::get_lowest_layer(*ws_).socket();
  beast::error_code ec;
  sock.open(tcp::v4(), ec);
  if (receiveBuffer > 0) sock.set_option(net::socket_base::receive_buffer_size(receiveBuffer), ec);
  ec = run([&](auto h) {
    beast::get_lowest_layer(*ws_).async_connect(
        tcp::endpoint(net::ip::address_v4::loopback(), port_), h);
  }, 5s);
  if (ec) {
    error_ = "connect: " + ec.message();
    return false;
  }
  http::response<http::string_body> res;
  ec = run([&](auto h) {
    ws_->async_handshake(res, "127.0.0.1:" + std::to_string(port_), path, h);
  }, 10s);
  if (ec) {
    error_ = "handshake: " + ec.message();
    if (ec == websocket::error::upgrade_declined) rejected_ = std::move(res);
    return false;
  }
  return true;
}

bool WsClient::sendText(const std::string& text, std::chrono::milliseconds timeout) {
  ws_->text(true);
  auto ec = run([&](auto h) { ws_->async_write(net::buffer(text), h); }, timeout);
  if (ec) error_ = "write: " + ec.message();
  return !ec;
}

bool WsClient::sendBinary(const std::vector<uint8_t>& bytes, std::chrono::milliseconds timeout) {
  ws_->binary(true);
  auto ec = run([&](auto h) { ws_->async_write(net::buffer(bytes), h); }, timeout);
  ws_->text(true);
  if (ec) error_ = "write: " + ec.message();
  return !ec;
}

std::optional<WsMessage> WsClient::read(std::chrono::milliseconds timeout) {
  buffer_.clear();
  auto ec = run([&](auto h) { ws_->async_read(buffer_, h); }, timeout);
  if (ec) {
    if (ec == websocket::error::closed) closed_ = true;
    error_ = "read: " + ec.message();
    return std::nullopt;
  }
  WsMessage m;
  m.binary = ws_->got_binary();
  m.data = beast::buffers_to_string(buffer_.data());
  return m;
}

std::optional<nlohmann::json> WsClient::readType(const std::string& type,
                                                 std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    auto m = read(left);
    if (!m) return std::nullopt;
    if (m->binary) continue;
    auto j = m->json();
    if (j.value("type", "") == type) return j;
  }
  return std::nullopt;
}

std::optional<Frame> WsClient::readFrameWithSeq(uint32_t seq, std::chrono::milliseconds timeout,
                                                int* framesSeen) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    auto m = read(left);
    if (!m) return std::nullopt;
    if (!m->binary) continue;
    std::span<const uint8_t> bytes(reinterpret_cast<const uint8_t*>(m->data.data()),
                                   m->data.size());
    std::string why;
    auto h = server::decodeFrameHeader(bytes, &why);
    if (!h) {
      error_ = "bad frame: " + why;
      return std::nullopt;
    }
    if (framesSeen) ++*framesSeen;
    if (h->seq >= seq) {
      Frame f;
      f.header = *h;
      f.jpeg.assign(bytes.begin() + server::FrameHeader::kSize, bytes.end());
      return f;
    }
  }
  error_ = "no frame with seq " + std::to_string(seq);
  return std::nullopt;
}

std::optional<websocket::close_reason> WsClient::awaitClose(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!closed_ && std::chrono::steady_clock::now() < deadline) {
    auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (!read(left) && !closed_) return std::nullopt;
  }
  if (!closed_) return std::nullopt;
  return ws_->reason();
}

void WsClient::close() {
  if (!ws_ || closed_) return;
  closed_ = true;
  if (ws_->is_open())
    run([&](auto h) { ws_->async_close(websocket::close_code::normal, h); }, 2s);
  beast::error_code ec;
  beast::get_lowest_layer(*ws_).socket().close(ec);
}

HttpResult httpRequest(unsigned short port, http::verb verb, const std::string& target,
                       const std::string& body, const std::string& contentType,
                       std::chrono::milliseconds timeout) {
  HttpResult out;
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  bool done = false;
  http::request<http::string_body> req{verb, target, 11};
  req.set(http::field::host, "127.0.0.1");
  if (!contentType.empty()) req.set(http::field::content_type, contentType);
  if (!body.empty() || verb == http::verb::post) {
    req.body() = body;
    req.prepare_payload();
  }
  req.keep_alive(false);
  beast::flat_buffer buffer;
  stream.expires_after(timeout);
  stream.async_connect(tcp::endpoint(net::ip::address_v4::loopback(), port),
                       [&](beast::error_code ec) {
    if (ec) {
      out.error = "connect: " + ec.message();
      done = true;
      return;
    }
    http::async_write(stream, req, [&](beast::error_code ec2, size_t) {
      if (ec2) {
        out.error = "write: " + ec2.message();
        done = true;
        return;
      }
      http::async_read(stream, buffer, out.response, [&](beast::error_code ec3, size_t) {
        if (ec3) out.error = "read: " + ec3.message();
        out.ok = !ec3;
        done = true;
      });
    });
  });
  ioc.run();
  return out;
}

std::string rawHttp(unsigned short port, const std::string& request,
                    std::chrono::milliseconds timeout) {
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  std::string response;
  std::array<char, 4096> chunk;
  stream.expires_after(timeout);
  std::function<void(beast::error_code, size_t)> onRead = [&](beast::error_code ec, size_t n) {
    response.append(chunk.data(), n);
    if (!ec) stream.async_read_some(net::buffer(chunk), onRead);
  };
  stream.async_connect(tcp::endpoint(net::ip::address_v4::loopback(), port),
                       [&](beast::error_code ec) {
    if (ec) return;
    net::async_write(stream, net::buffer(request), [&](beast::error_code ec2, size_t) {
      if (!ec2) stream.async_read_some(net::buffer(chunk), onRead);
    });
  });
  ioc.run();
  return response;
}

double metricValue(const std::string& text, const std::string& series) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(series + " ", 0) == 0) return std::stod(line.substr(series.size() + 1));
  }
  return -1;
}

}  // namespace sss::test
