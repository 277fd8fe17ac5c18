// sss-load: drives N WebSocket sessions against sssd the way a person dragging the camera
// would (an update every 1/60 s), and reports what they get back: frames per second per
// session, update-to-frame latency from the frame header's seq, and bytes per second.
//
//   sss-load --url ws://127.0.0.1:8080/ws --sessions 4 --seconds 10 [--width W --height H]
//            [--interactive-scale S] [--codec jpeg|vp8] [--video-quality Q] [--json]
//
// --interactive-scale sets the sessions' stream.interactive_scale (1 = every frame full size:
// the still-quality limit); the server default applies otherwise. The report adds the render
// and encode times the frame headers carry, so fps can be compared with 1 / (render time).
//
// A benchmark, not a test: it never fails on slow numbers. It only connects to loopback
// addresses, and it always ends: after --seconds it closes every session (and gives up on
// those that do not close within two more seconds).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include "frame_header.h"

namespace beast = boost::beast;
namespace net = boost::asio;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;
using json = nlohmann::json;

namespace {

struct Options {
  std::string host, port, path;
  int sessions = 1;
  double seconds = 10;
  unsigned width = 1280, height = 720;
  std::optional<double> interactiveScale;
  std::string codec = "jpeg";
  std::optional<int> videoQuality;
  bool json = false;
};

struct Stats {
  uint64_t frames = 0;
  uint64_t bytes = 0;
  uint64_t interactive = 0;
  uint64_t videoFrames = 0, videoBytes = 0, keyframes = 0;
  std::vector<double> latencyMs, renderMs, encodeMs;
  bool connected = false;
  std::string error;
};

class LoadSession : public std::enable_shared_from_this<LoadSession> {
 public:
  LoadSession(net::io_context& ioc, const Options& o, int index)
      : opts_(o), index_(index), resolver_(ioc), ws_(ioc), ticker_(ioc) {}

  void start(const tcp::resolver::results_type& endpoints, Clock::time_point end) {
    end_ = end;
    beast::get_lowest_layer(ws_).async_connect(
        endpoints, [self = shared_from_this()](beast::error_code ec, const tcp::endpoint&) {
          if (ec) return self->fail("connect", ec);
          self->ws_.async_handshake(self->opts_.host + ":" + self->opts_.port, self->opts_.path,
                                    [self](beast::error_code ec2) {
                                      if (ec2) return self->fail("handshake", ec2);
                                      self->stats_.connected = true;
                                      self->do_read();
                                      if (self->opts_.codec != "jpeg") {
                                        json codec = {{"type", "codec"}, {"seq", 0}, {"codec", self->opts_.codec}};
                                        if (self->opts_.videoQuality) codec["quality"] = *self->opts_.videoQuality;
                                        self->pendingCodec_ = codec;
                                      }
                                      if (self->opts_.interactiveScale)
                                        self->pendingStream_ = json{
                                            {"type", "params"},
                                            {"seq", 0},
                                            {"params", {{"stream", {{"interactive_scale", *self->opts_.interactiveScale}}}}}};
                                      self->send(json{{"type", "resize"},
                                                      {"seq", ++self->seq_},
                                                      {"width", self->opts_.width},
                                                      {"height", self->opts_.height}});
                                      self->tick();
                                    });
        });
  }

  void stop() {
    stopping_ = true;
    ticker_.cancel();
    if (stats_.connected && !closing_) {
      closing_ = true;
      ws_.async_close(websocket::close_code::normal, [self = shared_from_this()](auto) {});
    }
  }
  void kill() {
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().close(ec);
  }
  const Stats& stats() const { return stats_; }

 private:
  void fail(const char* what, beast::error_code ec) {
    if (!stopping_ && stats_.error.empty())
      stats_.error = std::string(what) + ": " + ec.message();
    ticker_.cancel();
  }

  // 60 Hz camera updates: an orbit, different per session so frames differ.
  void tick() {
    if (stopping_) return;
    const double t = std::chrono::duration<double>(Clock::now() - start_).count();
    if (!writing_ && pendingCodec_) {
      send(*pendingCodec_);
      pendingCodec_.reset();
    } else if (!writing_ && pendingStream_) {
      send(*pendingStream_);
      pendingStream_.reset();
    } else if (!writing_) {
      send(json{{"type", "params"},
                {"seq", ++seq_},
                {"params", {{"camera", {{"yaw", std::fmod(40.0 * t + 17.0 * index_, 360.0) - 180.0},
                                        {"pitch", 10.0 * std::sin(t)}}}}}});
    }
    next_ += std::chrono::microseconds(16667);
    ticker_.expires_at(next_);
    ticker_.async_wait([self = shared_from_this()](beast::error_code ec) {
      if (!ec) self->tick();
    });
  }

  void send(const json& message) {
    if (writing_ || closing_) return;  // one write at a time; skipping a tick is what a
                                       // throttled browser would do too
    out_ = message.dump();
    sent_[static_cast<uint32_t>(message["seq"].get<uint64_t>())] = Clock::now();
    writing_ = true;
    ws_.text(true);
    ws_.async_write(net::buffer(out_), [self = shared_from_this()](beast::error_code ec, size_t) {
      self->writing_ = false;
      if (ec) self->fail("write", ec);
    });
  }

  void do_read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, size_t) {
      if (ec) return self->fail("read", ec);
      self->on_message();
      self->do_read();
    });
  }

  void on_message() {
    const auto now = Clock::now();
    if (ws_.got_binary()) {
      auto data = buffer_.data();
      std::span<const uint8_t> bytes(static_cast<const uint8_t*>(data.data()), data.size());
      if (auto h = sss::server::decodeFrameHeader(bytes)) {
        if (now < end_) {
          ++stats_.frames;
          stats_.bytes += bytes.size();
          if (h->interactive()) ++stats_.interactive;
          if (h->video()) {
            ++stats_.videoFrames;
            stats_.videoBytes += bytes.size();
            if (h->keyframe()) ++stats_.keyframes;
          }
          stats_.renderMs.push_back(h->renderMs);
          stats_.encodeMs.push_back(h->encodeMs);
          if (h->seq > lastMeasuredSeq_) {
            // The first frame showing update `seq`: its latency is what the user feels.
            auto it = sent_.find(h->seq);
            if (it != sent_.end())
              stats_.latencyMs.push_back(
                  std::chrono::duration<double, std::milli>(now - it->second).count());
            lastMeasuredSeq_ = h->seq;
          }
        }
        // Forget sends that can no longer be matched (bounded memory for long runs).
        for (auto it = sent_.begin(); it != sent_.end();)
          it = it->first <= h->seq ? sent_.erase(it) : std::next(it);
      }
    }
    buffer_.consume(buffer_.size());
  }

  const Options& opts_;
  const int index_;
  tcp::resolver resolver_;
  websocket::stream<beast::tcp_stream> ws_;
  net::steady_timer ticker_;
  beast::flat_buffer buffer_;
  std::string out_;
  bool writing_ = false, stopping_ = false, closing_ = false;
  uint32_t seq_ = 0, lastMeasuredSeq_ = 0;
  std::unordered_map<uint32_t, Clock::time_point> sent_;
  std::optional<json> pendingStream_;  // the --interactive-scale patch, sent after the resize
  std::optional<json> pendingCodec_;   // the --codec message, sent first
  Clock::time_point start_ = Clock::now(), next_ = Clock::now(), end_;
  Stats stats_;
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double rank = p / 100.0 * (v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(rank));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (rank - lo);
}

int usage(const char* why) {
  if (why) std::cerr << "sss-load: " << why << "\n";
  std::cerr << "usage: sss-load --url ws://HOST:PORT/ws [--sessions N] [--seconds T]\n"
               "                [--width W --height H] [--interactive-scale S]\n"
               "                [--codec jpeg|vp8] [--video-quality Q] [--json]\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  std::string url;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&]() -> std::optional<std::string> {
      if (i + 1 >= argc) return std::nullopt;
      return std::string(argv[++i]);
    };
    try {
      if (a == "--url") url = value().value();
      else if (a == "--sessions") o.sessions = std::stoi(value().value());
      else if (a == "--seconds") o.seconds = std::stod(value().value());
      else if (a == "--width") o.width = static_cast<unsigned>(std::stoul(value().value()));
      else if (a == "--height") o.height = static_cast<unsigned>(std::stoul(value().value()));
      else if (a == "--json") o.json = true;
      else if (a == "--interactive-scale") o.interactiveScale = std::stod(value().value());
      else if (a == "--codec") o.codec = value().value();
      else if (a == "--video-quality") o.videoQuality = std::stoi(value().value());
      else if (a == "--help" || a == "-h") return usage(nullptr), 0;
      else return usage(("unknown option " + a).c_str());
    } catch (const std::exception&) {
      return usage(("option " + a + " needs a valid value").c_str());
    }
  }
  if (o.sessions < 1 || o.sessions > 256) return usage("--sessions must be in 1..256");
  if (!(o.seconds > 0 && o.seconds <= 3600)) return usage("--seconds must be in (0, 3600]");
  if (url.rfind("ws://", 0) != 0) return usage("--url must be ws://HOST:PORT/PATH");
  if (o.codec != "jpeg" && o.codec != "vp8") return usage("--codec must be jpeg or vp8");
  {
    std::string rest = url.substr(5);
    auto slash = rest.find('/');
    std::string hostport = rest.substr(0, slash);
    o.path = slash == std::string::npos ? "/ws" : rest.substr(slash);
    auto colon = hostport.rfind(':');
    if (colon == std::string::npos) return usage("--url needs a port");
    o.host = hostport.substr(0, colon);
    o.port = hostport.substr(colon + 1);
    if (o.host.size() > 2 && o.host.front() == '[') o.host = o.host.substr(1, o.host.size() - 2);
  }

  net::io_context ioc;
  beast::error_code ec;
  tcp::resolver resolver(ioc);
  auto endpoints = resolver.resolve(o.host, o.port, ec);
  if (ec) return usage(("cannot resolve " + o.host + ": " + ec.message()).c_str());
  for (const auto& e : endpoints)
    if (!e.endpoint().address().is_loopback())
      return usage(("refusing non-loopback address " + e.endpoint().address().to_string() +
                    ": sss-load only loads a local server")
                       .c_str());

  const auto start = Clock::now();
  const auto end = start + std::chrono::duration_cast<Clock::duration>(
                               std::chrono::duration<double>(o.seconds));
  std::vector<std::shared_ptr<LoadSession>> sessions;
  for (int i = 0; i < o.sessions; ++i) {
    sessions.push_back(std::make_shared<LoadSession>(ioc, o, i));
    sessions.back()->start(endpoints, end);
  }
  net::steady_timer stopTimer(ioc), killTimer(ioc);
  stopTimer.expires_at(end);
  stopTimer.async_wait([&](beast::error_code) {
    for (auto& s : sessions) s->stop();
    killTimer.expires_after(std::chrono::seconds(2));
    killTimer.async_wait([&](beast::error_code) {
      for (auto& s : sessions) s->kill();
    });
  });
  ioc.run_for(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.seconds)) +
              std::chrono::seconds(5));

  std::vector<double> fps, latency, render, encode;
  double totalFps = 0, bytes = 0, interactive = 0, frames = 0, videoFrames = 0, videoBytes = 0,
         keyframes = 0;
  std::vector<std::string> errors;
  for (auto& s : sessions) {
    const auto& st = s->stats();
    fps.push_back(st.frames / o.seconds);
    totalFps += fps.back();
    bytes += static_cast<double>(st.bytes);
    latency.insert(latency.end(), st.latencyMs.begin(), st.latencyMs.end());
    render.insert(render.end(), st.renderMs.begin(), st.renderMs.end());
    encode.insert(encode.end(), st.encodeMs.begin(), st.encodeMs.end());
    interactive += double(st.interactive);
    videoFrames += double(st.videoFrames);
    videoBytes += double(st.videoBytes);
    keyframes += double(st.keyframes);
    frames += double(st.frames);
    if (!st.error.empty()) errors.push_back(st.error);
  }
  const double p50 = percentile(latency, 50), p95 = percentile(latency, 95),
               p99 = percentile(latency, 99);
  if (o.json) {
    json j = {{"sessions", o.sessions},
              {"seconds", o.seconds},
              {"width", o.width},
              {"height", o.height},
              {"aggregate_fps", totalFps},
              {"per_session_fps", fps},
              {"latency_ms", {{"p50", p50}, {"p95", p95}, {"p99", p99}}},
              {"bytes_per_s", bytes / o.seconds},
              {"codec", o.codec},
              {"video_frames", videoFrames},
              {"video_bytes_per_s", videoBytes / o.seconds},
              {"keyframes", keyframes},
              {"interactive_fraction", frames > 0 ? interactive / frames : 0.0},
              {"render_ms", {{"p50", percentile(render, 50)}, {"p95", percentile(render, 95)}}},
              {"encode_ms", {{"p50", percentile(encode, 50)}, {"p95", percentile(encode, 95)}}},
              {"errors", errors}};
    std::cout << j.dump() << "\n";
  } else {
    std::printf("sessions %d, %.1f s, %ux%u\n", o.sessions, o.seconds, o.width, o.height);
    for (size_t i = 0; i < fps.size(); ++i) std::printf("  session %zu: %.1f fps\n", i, fps[i]);
    std::printf("aggregate %.1f fps; update-to-frame latency p50 %.0f ms, p95 %.0f ms, "
                "p99 %.0f ms; %.0f KB/s\n",
                totalFps, p50, p95, p99, bytes / o.seconds / 1024.0);
    std::printf("frames: %.0f%% interactive; render p50 %.1f ms (p95 %.1f), encode p50 %.1f ms; "
                "fps x render p50 = %.2f\n",
                frames > 0 ? 100.0 * interactive / frames : 0.0, percentile(render, 50), percentile(render, 95),
                percentile(encode, 50), totalFps * percentile(render, 50) / 1000.0);
    std::printf("codec %s: %.0f video frames (%.0f keyframes), video %.0f KB/s of %.0f KB/s\n",
                o.codec.c_str(), videoFrames, keyframes, videoBytes / o.seconds / 1024.0,
                bytes / o.seconds / 1024.0);
    for (auto& e : errors) std::printf("  error: %s\n", e.c_str());
  }
  return errors.empty() ? 0 : 1;
}
