// sss-load: drives N WebSocket sessions against sssd the way a person dragging the camera
// would (an update every 1/60 s), and reports what they get back: frames per second per
// session, update-to-frame latency from the frame header's seq, and bytes per second.
//
//   sss-load --url ws://127.0.0.1:8080/ws --sessions 4 --seconds 10 [--width W --height H]
//            [--interactive-scale S] [--still-samples N] [--codec jpeg|vp8] [--video-quality Q]
//            [--viewers N] [--models ID,ID,...] [--converge | --mixed] [--fidelity N] [--json]
//
// Scenarios (converged stills: rest_cycle.h says what is measured):
// - default: every session drags (an update each 1/60 s);
// - --converge: every session drags for a moment, then rests: the time until the
//   still_samples still is on screen, and the latency of an update sent while the view refines
//   against one sent while it is idle;
// - --mixed: sessions - 1 draggers for --seconds alone, then again for --seconds with one more
//   session resting and refining: the draggers' fps without and with it.
//
// --interactive-scale sets the sessions' stream.interactive_scale (1 = every frame full size:
// the still-quality limit); the server default applies otherwise. The report adds the render
// and encode times the frame headers carry, so fps can be compared with 1 / (render time).
// --viewers N shares every session (docs/review.md) and opens N view-only viewers on each
// (/ws?watch=TOKEN) that read every frame: the drivers' fps and latency with and without
// viewers show what the fan-out costs; the report adds the viewers' frame rates.
// --models A,B,... gives session i the model list[i % n] (scene.model: an id or name of
// GET /api/models; "lee-perry-smith" is the built-in head): the per-session frame rates and
// render times show how sessions with different models share the renderer (docs/models.md).
// --fidelity N (dragging only) keeps N of session 0's frames, spread over the run,
// and after it compares each, as the client shows it, with the still of the same pose that
// POST /api/render makes (motion_fidelity.h): the picture in motion as a PSNR figure.
//
// A benchmark, not a test: it never fails on slow numbers. It only connects to loopback
// addresses, and it always ends: after --seconds it closes every session (and gives up on
// those that do not close within two more seconds).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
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
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include "command_line.h"
#include "motion_fidelity.h"
#include "rest_cycle.h"
#include "stream/frame_header.h"

namespace beast = boost::beast;
namespace net = boost::asio;
namespace http = beast::http;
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
  std::optional<int> stillSamples;  // stream.still_samples; the server's default otherwise
  enum class Scenario { Drag, Converge, Mixed } scenario = Scenario::Drag;
  std::string codec = "jpeg";
  std::optional<int> videoQuality;
  int viewers = 0;  // per session
  std::vector<std::string> models;  // session i shows models[i % size]; empty: the default
  std::string environment;          // environment.id of every session; empty: the server's
  int fidelity = 0;                 // session 0's frames compared with stills of their pose
  int fidelitySamples = 16;         // the stills' samples
  bool json = false;
};

// One of session 0's frames while dragging (--fidelity), decoded, and the camera it shows.
struct FidelityFrame {
  json camera;
  sss::load::RgbImage image;
};

struct Stats {
  uint64_t frames = 0;
  uint64_t bytes = 0;
  uint64_t interactive = 0;
  uint64_t videoFrames = 0, videoBytes = 0, keyframes = 0;
  std::vector<double> latencyMs, renderMs, encodeMs;
  bool connected = false;
  std::string error;
  std::optional<sss::load::RestFigures> rest;  // resting sessions only
  std::vector<FidelityFrame> fidelity;          // session 0 with --fidelity
};

using RestMode = sss::load::RestCycle::Mode;

// A view-only viewer of a shared session: reads and counts frames, sends nothing.
class ViewerLoad : public std::enable_shared_from_this<ViewerLoad> {
 public:
  ViewerLoad(net::io_context& ioc, const Options& o) : opts_(o), ws_(ioc) {}

  void start(const tcp::resolver::results_type& endpoints, const std::string& token,
             Clock::time_point end) {
    end_ = end;
    beast::get_lowest_layer(ws_).async_connect(
        endpoints, [self = shared_from_this(), token](beast::error_code ec, const tcp::endpoint&) {
          if (ec) return self->fail("viewer connect", ec);
          self->ws_.async_handshake(self->opts_.host + ":" + self->opts_.port,
                                    self->opts_.path + "?watch=" + token,
                                    [self](beast::error_code ec2) {
                                      if (ec2) return self->fail("viewer handshake", ec2);
                                      self->connected_ = true;
                                      self->do_read();
                                    });
        });
  }
  void stop() {
    stopping_ = true;
    if (connected_ && !closing_) {
      closing_ = true;
      ws_.async_close(websocket::close_code::normal, [self = shared_from_this()](auto) {});
    }
  }
  void kill() {
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().close(ec);
  }
  uint64_t frames() const { return frames_; }
  const std::string& error() const { return error_; }

 private:
  void fail(const char* what, beast::error_code ec) {
    if (!stopping_ && error_.empty()) error_ = std::string(what) + ": " + ec.message();
  }
  void do_read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, size_t) {
      if (ec) {
        if (ec == websocket::error::closed && !self->stopping_)
          self->error_ = "viewer closed by the server: " + std::string(self->ws_.reason().reason);
        else
          self->fail("viewer read", ec);
        return;
      }
      if (self->ws_.got_binary() && Clock::now() < self->end_) ++self->frames_;
      self->buffer_.consume(self->buffer_.size());
      self->do_read();
    });
  }

  const Options& opts_;
  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
  bool connected_ = false, stopping_ = false, closing_ = false;
  uint64_t frames_ = 0;
  std::string error_;
  Clock::time_point end_;
};

class LoadSession : public std::enable_shared_from_this<LoadSession> {
 public:
  // `rest`: a resting viewer (rest_cycle.h) instead of one that drags all the time.
  LoadSession(net::io_context& ioc, const Options& o, int index, std::optional<RestMode> rest = {})
      : opts_(o), index_(index), restMode_(rest), ioc_(ioc), resolver_(ioc), ws_(ioc), ticker_(ioc) {}

  void start(const tcp::resolver::results_type& endpoints, Clock::time_point end) {
    end_ = end;
    endpoints_ = endpoints;
    beast::get_lowest_layer(ws_).async_connect(
        endpoints, [self = shared_from_this()](beast::error_code ec, const tcp::endpoint&) {
          if (ec) return self->fail("connect", ec);
          // As browsers do for WebSockets: without it Nagle holds an update back while an
          // earlier one is unacknowledged, which adds ~18 ms when the frames coming back are
          // small (a 448x252 VP8 delta is under 1 KB) and the ACK waits for them.
          beast::error_code nodelayEc;
          beast::get_lowest_layer(self->ws_).socket().set_option(tcp::no_delay(true), nodelayEc);
          self->ws_.async_handshake(self->opts_.host + ":" + self->opts_.port, self->opts_.path,
                                    [self](beast::error_code ec2) {
                                      if (ec2) return self->fail("handshake", ec2);
                                      self->stats_.connected = true;
                                      self->do_read();
                                      if (self->opts_.codec != "jpeg") {
                                        json codec = {{"type", "codec"}, {"seq", 0}, {"codec", self->opts_.codec}};
                                        if (self->opts_.videoQuality) codec["quality"] = *self->opts_.videoQuality;
                                        self->control_.push_back(codec);
                                      }
                                      json stream = json::object();
                                      if (self->opts_.interactiveScale)
                                        stream["interactive_scale"] = *self->opts_.interactiveScale;
                                      if (self->opts_.stillSamples)
                                        stream["still_samples"] = *self->opts_.stillSamples;
                                      if (!stream.empty())
                                        self->control_.push_back(json{
                                            {"type", "params"}, {"seq", 0}, {"params", {{"stream", stream}}}});
                                      if (!self->opts_.models.empty())
                                        self->control_.push_back(json{
                                            {"type", "params"}, {"seq", 0},
                                            {"params", {{"scene", {{"model", self->model()}}}}}});
                                      if (!self->opts_.environment.empty())
                                        self->control_.push_back(json{
                                            {"type", "params"}, {"seq", 0},
                                            {"params", {{"environment", {{"id", self->opts_.environment}}}}}});
                                      if (self->opts_.viewers > 0)
                                        self->control_.push_back(
                                            json{{"type", "share"}, {"seq", 0}});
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
    for (auto& v : viewers_) v->stop();
    if (stats_.connected && !closing_) {
      closing_ = true;
      ws_.async_close(websocket::close_code::normal, [self = shared_from_this()](auto) {});
    }
  }
  void kill() {
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().close(ec);
    for (auto& v : viewers_) v->kill();
  }
  const Stats& stats() {
    if (rest_) stats_.rest = rest_->figures();
    return stats_;
  }
  const std::vector<std::shared_ptr<ViewerLoad>>& viewers() const { return viewers_; }
  // The model this session shows (--models), or "" for the server's default.
  std::string model() const {
    return opts_.models.empty() ? "" : opts_.models[size_t(index_) % opts_.models.size()];
  }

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
    if (!writing_ && !control_.empty()) {
      send(control_.front());
      control_.pop_front();
    } else if (!writing_ && restMode_) {
      // A resting viewer sends what its cycle asks for (nothing until the hello is in).
      const auto what = rest_ ? rest_->onTick(Clock::now()) : sss::load::RestCycle::Send::Nothing;
      if (what != sss::load::RestCycle::Send::Nothing) {
        send(cameraUpdate(++seq_, t));
        rest_->sent(what, seq_, Clock::now());
      }
    } else if (!writing_) {
      const json update = cameraUpdate(++seq_, t);
      if (keepsFidelityFrames()) poses_[seq_] = update["params"]["camera"];
      send(update);
    }
    next_ += std::chrono::microseconds(16667);
    ticker_.expires_at(next_);
    ticker_.async_wait([self = shared_from_this()](beast::error_code ec) {
      if (!ec) self->tick();
    });
  }

  // A camera orbit, different per session so frames differ.
  json cameraUpdate(uint32_t seq, double t) const {
    return {{"type", "params"},
            {"seq", seq},
            {"params", {{"camera", {{"yaw", std::fmod(40.0 * t + 17.0 * index_, 360.0) - 180.0},
                                    {"pitch", 10.0 * std::sin(t)}}}}}};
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
        // A frame lit by the previous map while --environment's is prepared is not the load
        // being measured (a map the server has prepared before comes at once).
        if (now < end_ && !h->environmentPending()) {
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
        if (keepsFidelityFrames())
          keepFidelityFrame(*h, bytes.subspan(bytes.size() - h->payloadBytes), now < end_ && !h->environmentPending());
        if (rest_ && now < end_) rest_->onFrame(*h, now);
        // Forget sends that can no longer be matched (bounded memory for long runs).
        for (auto it = sent_.begin(); it != sent_.end();)
          it = it->first <= h->seq ? sent_.erase(it) : std::next(it);
        for (auto it = poses_.begin(); it != poses_.end();)
          it = it->first < h->seq ? poses_.erase(it) : std::next(it);
      }
    } else if (restMode_ && !rest_) {
      // The hello: the still_samples the resting viewer waits for (ours, or the server's).
      const auto data = buffer_.data();
      const auto hello = json::parse(std::string_view(static_cast<const char*>(data.data()), data.size()),
                                     nullptr, false);
      if (hello.is_object() && hello.value("type", "") == "hello") {
        const int defaultSamples = hello["params"]["stream"].value("still_samples", 1);
        rest_.emplace(*restMode_, uint32_t(opts_.stillSamples.value_or(defaultSamples)),
                      uint32_t(index_) * 7919u + 1u);
      }
    } else if (opts_.viewers > 0 && viewers_.empty()) {
      // The answer to our share: open the viewers on its token.
      auto data = buffer_.data();
      auto j = json::parse(std::string_view(static_cast<const char*>(data.data()), data.size()),
                           nullptr, false);
      if (j.is_object() && j.value("type", "") == "shared") {
        for (int i = 0; i < opts_.viewers; ++i) {
          viewers_.push_back(std::make_shared<ViewerLoad>(ioc_, opts_));
          viewers_.back()->start(endpoints_, j.value("token", ""), end_);
        }
      } else if (j.is_object() && j.value("type", "") == "error") {
        stats_.error = "share refused: " + j.dump();
      }
    }
    buffer_.consume(buffer_.size());
  }

  bool keepsFidelityFrames() const { return opts_.fidelity > 0 && index_ == 0 && !restMode_; }

  // Decodes every video frame (a delta needs the ones before it, measured or not) and keeps the
  // first `measured` frame after each of --fidelity instants spread over the run whose pose is
  // known: an interactive frame, or at interactive_scale 1 a first still (never a refinement).
  void keepFidelityFrame(const sss::server::FrameHeader& h, std::span<const uint8_t> payload, bool measured) {
    const auto now = Clock::now();
    std::optional<sss::load::RgbImage> decoded;
    if (h.codec() == sss::server::FrameHeader::kCodecVp8) {
      if (!vp8_) vp8_ = std::make_unique<sss::bench::Vp8Decoder>();
      decoded = sss::load::decodeVp8(*vp8_, payload);
    }
    const auto& kept = stats_.fidelity;
    const double span = std::chrono::duration<double>(end_ - start_).count();
    const auto due = start_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                                  span * (double(kept.size()) + 0.5) / double(opts_.fidelity)));
    auto pose = poses_.find(h.seq);
    if (!measured || int(kept.size()) >= opts_.fidelity || now < due || h.refinement() || pose == poses_.end()) return;
    if (!h.video()) decoded = sss::load::decodeJpeg(payload);
    if (decoded) stats_.fidelity.push_back({pose->second, std::move(*decoded)});
  }

  const Options& opts_;
  const int index_;
  const std::optional<RestMode> restMode_;
  std::optional<sss::load::RestCycle> rest_;
  net::io_context& ioc_;
  tcp::resolver::results_type endpoints_;
  tcp::resolver resolver_;
  websocket::stream<beast::tcp_stream> ws_;
  net::steady_timer ticker_;
  beast::flat_buffer buffer_;
  std::string out_;
  bool writing_ = false, stopping_ = false, closing_ = false;
  uint32_t seq_ = 0, lastMeasuredSeq_ = 0;
  std::unordered_map<uint32_t, Clock::time_point> sent_;
  std::unordered_map<uint32_t, json> poses_;  // --fidelity: the camera each update sent
  std::unique_ptr<sss::bench::Vp8Decoder> vp8_;  // --fidelity with --codec vp8
  std::deque<json> control_;  // the --codec message, the --interactive-scale patch and the share, after the resize
  std::vector<std::shared_ptr<ViewerLoad>> viewers_;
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

int fail(const std::string& why) {
  std::cerr << "sss-load: " << why << "\n";
  return 2;
}

// The command line into `o`: an exit code when sss-load is not to run (0 after --help, 2 for
// bad options). The ranges are those sssd checks (stream.* of proto/render_params.schema.json,
// the renderer's sizes): refused here, a value would only come back as the server's error.
std::optional<int> parseOptions(int argc, char** argv, Options& o) {
  std::string url, scenario = "drag";
  double interactiveScale = 0.5;
  int stillSamples = 1, videoQuality = 1;
  sss::cli::CommandLine cli("sss-load", "sss-load: WebSocket sessions against a local sssd, dragging the camera "
                                        "(docs/load.md)");
  cli.value("--url", "ws://HOST:PORT/PATH", "the server's /ws", [&url](const std::string& v) {
       if (v.rfind("ws://", 0) != 0) return std::string("must be ws://HOST:PORT/PATH");
       url = v;
       return std::string();
     }).note("required");
  cli.number("--sessions", o.sessions, 1, 256, "sessions at once");
  cli.number("--seconds", o.seconds, 0.1, 3600.0, "how long each scenario runs");
  cli.number("--width", o.width, 16u, 4096u, "the sessions' view width");
  cli.number("--height", o.height, 16u, 4096u, "the sessions' view height");
  auto& scale = cli.number("--interactive-scale", interactiveScale, 0.1, 1.0,
                           "the sessions' stream.interactive_scale (1: every frame full size)")
                    .byDefault("the server's");
  auto& still = cli.number("--still-samples", stillSamples, 1, 64, "the sessions' stream.still_samples")
                    .byDefault("the server's");
  cli.choice("--codec", o.codec, {"jpeg", "vp8"}, "how the interactive frames are sent");
  auto& quality = cli.number("--video-quality", videoQuality, 1, 100, "the video's constant quality")
                      .byDefault("the server's");
  cli.number("--viewers", o.viewers, 0, 1024, "view-only viewers on each session (docs/review.md)");
  cli.value("--models", "ID,ID,...", "session i shows model i modulo the list (an id or name of GET /api/models)",
            [&o](const std::string& list) {
              std::vector<std::string> models;
              for (size_t at = 0; at <= list.size();) {
                const size_t comma = std::min(list.find(',', at), list.size());
                if (comma > at) models.push_back(list.substr(at, comma - at));
                at = comma + 1;
              }
              if (models.empty()) return std::string("must name at least one id or name");
              o.models = models;
              return std::string();
            })
      .byDefault("the server's model");
  cli.text("--environment", o.environment, "ID",
           "environment.id of every session (an id or name of GET /api/environments); the warm-up covers its "
           "preparation")
      .byDefault("the server's");
  cli.switches("--converge{converge},--mixed{mixed}", scenario,
               "the scenario: every session drags, then rests (--converge); draggers without and with a resting "
               "session (--mixed)")
      .byDefault("every session drags");
  cli.number("--fidelity", o.fidelity, 0, 200,
             "compare this many of session 0's frames, spread over the run, with the still of their "
             "pose (POST /api/render): PSNR on the model's pixels (dragging only; 0: off)");
  cli.number("--fidelity-samples", o.fidelitySamples, 1, 64, "samples of those stills");
  cli.flag("--json", o.json, "print the figures as JSON");
  if (auto exitCode = cli.parseOrExit(argc, argv)) return exitCode;

  if (scale.given()) o.interactiveScale = interactiveScale;
  if (still.given()) o.stillSamples = stillSamples;
  if (quality.given()) o.videoQuality = videoQuality;
  o.scenario = scenario == "converge" ? Options::Scenario::Converge
               : scenario == "mixed"  ? Options::Scenario::Mixed
                                      : Options::Scenario::Drag;
  if (url.empty()) return fail("--url must be ws://HOST:PORT/PATH (see --help)");
  if (o.fidelity > 0 && o.scenario != Options::Scenario::Drag)
    return fail("--fidelity measures dragging sessions: not with --converge or --mixed");
  if (o.scenario == Options::Scenario::Mixed && o.sessions < 2)
    return fail("--mixed needs --sessions 2 or more: the draggers and one resting session");
  std::string rest = url.substr(5);
  auto slash = rest.find('/');
  std::string hostport = rest.substr(0, slash);
  o.path = slash == std::string::npos ? "/ws" : rest.substr(slash);
  auto colon = hostport.rfind(':');
  if (colon == std::string::npos) return fail("--url needs a port");
  o.host = hostport.substr(0, colon);
  o.port = hostport.substr(colon + 1);
  if (o.host.size() > 2 && o.host.front() == '[') o.host = o.host.substr(1, o.host.size() - 2);
  return std::nullopt;
}

// One run: the sessions and the io_context they live on (declared first: destroyed last).
struct Run {
  std::unique_ptr<net::io_context> ioc = std::make_unique<net::io_context>();
  std::vector<std::shared_ptr<LoadSession>> sessions;
  std::vector<Stats> stats() const {
    std::vector<Stats> out;
    for (const auto& s : sessions) out.push_back(s->stats());
    return out;
  }
};

// Runs o.sessions sessions for o.seconds (roles[i]: resting, else dragging). Always ends: after
// the window every session is closed, and killed 2 s later.
Run runSessions(const Options& o, const tcp::resolver::results_type& endpoints,
                std::vector<std::optional<RestMode>> roles) {
  roles.resize(size_t(o.sessions));
  Run run;
  net::io_context& ioc = *run.ioc;
  std::vector<std::shared_ptr<LoadSession>>& sessions = run.sessions;
  const auto start = Clock::now();
  const auto end = start + std::chrono::duration_cast<Clock::duration>(
                               std::chrono::duration<double>(o.seconds));
  for (int i = 0; i < o.sessions; ++i) {
    sessions.push_back(std::make_shared<LoadSession>(ioc, o, i, roles[size_t(i)]));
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

  return run;
}

// POST /api/render of `params` at the view's size as a PNG; nullopt with `error` set otherwise.
std::optional<sss::load::RgbImage> renderStill(const Options& o, const json& params, int samples, std::string& error) {
  net::io_context ioc;
  tcp::resolver resolver(ioc);
  beast::tcp_stream stream(ioc);
  beast::error_code ec;
  stream.expires_after(std::chrono::seconds(120));
  stream.connect(resolver.resolve(o.host, o.port, ec), ec);
  if (ec) return error = "render: connect: " + ec.message(), std::nullopt;
  http::request<http::string_body> req{http::verb::post, "/api/render", 11};
  req.set(http::field::host, o.host + ":" + o.port);
  req.set(http::field::content_type, "application/json");
  req.body() = json{{"params", params}, {"width", o.width}, {"height", o.height}, {"format", "png"}, {"samples", samples}}
                   .dump();
  req.prepare_payload();
  http::write(stream, req, ec);
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  parser.body_limit(256u << 20);
  if (!ec) http::read(stream, buffer, parser, ec);
  if (ec) return error = "render: " + ec.message(), std::nullopt;
  const auto& res = parser.get();
  if (res.result() != http::status::ok)
    return error = "render: HTTP " + std::to_string(res.result_int()) + " " + res.body().substr(0, 300), std::nullopt;
  auto image = sss::load::decodePng(std::span(reinterpret_cast<const uint8_t*>(res.body().data()), res.body().size()));
  if (!image) error = "render: the answer is not a PNG";
  return image;
}

// --fidelity's figures: PSNR in dB, one per kept frame; the frames' size; what went wrong.
struct FidelityFigures {
  std::vector<double> psnr;
  std::string frameSize;
  std::vector<std::string> errors;
};

// --fidelity, after the run: each kept frame, scaled to the view as the client shows it, against
// the still of its pose over the model's pixels.
FidelityFigures measureFidelity(const Options& o, const std::string& model, const std::vector<FidelityFrame>& frames) {
  FidelityFigures out;
  if (!frames.empty())
    out.frameSize = std::to_string(frames[0].image.width) + "x" + std::to_string(frames[0].image.height);
  for (const auto& f : frames) {
    json params = {{"camera", f.camera}};
    if (!o.environment.empty()) params["environment"] = {{"id", o.environment}};
    if (!model.empty()) params["scene"] = {{"model", model}};
    std::string error;
    auto still = renderStill(o, params, o.fidelitySamples, error);
    json maskParams = params;
    maskParams["debug"] = {{"view", "depth"}};
    maskParams["post"] = {{"aa", "none"}};
    auto depth = still ? renderStill(o, maskParams, 1, error) : std::nullopt;
    if (!depth) {
      out.errors.push_back("fidelity: " + error);
      return out;
    }
    try {
      out.psnr.push_back(sss::load::psnrOverMask(sss::load::scaleBilinear(f.image, o.width, o.height), *still,
                                                 sss::load::geometryMask(*depth)));
    } catch (const std::invalid_argument& e) {
      out.errors.push_back(std::string("fidelity: ") + e.what());
      return out;
    }
  }
  if (int(frames.size()) < o.fidelity)
    out.errors.push_back("fidelity: only " + std::to_string(frames.size()) + " of " + std::to_string(o.fidelity) +
                     " frames kept (too few frames in the run)");
  return out;
}

// The default scenario's report (every session drags), with --fidelity's figures.
int reportDrag(const Options& o, const std::vector<std::shared_ptr<LoadSession>>& sessions,
               const FidelityFigures& fidelity) {
  std::vector<double> fps, latency, render, encode, viewerFps, sessionRender;
  json perModel = json::object();
  double totalFps = 0, bytes = 0, interactive = 0, frames = 0, videoFrames = 0, videoBytes = 0,
         keyframes = 0;
  std::vector<std::string> errors;
  for (auto& s : sessions) {
    const auto& st = s->stats();
    fps.push_back(st.frames / o.seconds);
    totalFps += fps.back();
    sessionRender.push_back(percentile(st.renderMs, 50));
    if (!o.models.empty()) {
      json& m = perModel[s->model()];
      if (!m.is_object()) m = json::object();
      m["sessions"] = m.value("sessions", 0) + 1;
      m["fps"] = m.value("fps", 0.0) + fps.back();
      // The render time this model's sessions took, per second of the run.
      double busy = 0;
      for (double r : st.renderMs) busy += r;
      m["render_ms_per_s"] = m.value("render_ms_per_s", 0.0) + busy / o.seconds;
    }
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
    for (const auto& v : s->viewers()) {
      viewerFps.push_back(v->frames() / o.seconds);
      if (!v->error().empty()) errors.push_back(v->error());
    }
    if (o.viewers > 0 && int(s->viewers().size()) < o.viewers)
      errors.push_back("session " + std::to_string(&s - &sessions[0]) + ": only " +
                       std::to_string(s->viewers().size()) + " of " + std::to_string(o.viewers) +
                       " viewers started (no share answer)");
  }
  const double p50 = percentile(latency, 50), p95 = percentile(latency, 95),
               p99 = percentile(latency, 99);
  errors.insert(errors.end(), fidelity.errors.begin(), fidelity.errors.end());
  const std::vector<double>& psnr = fidelity.psnr;
  const std::string& frameSize = fidelity.frameSize;
  if (o.json) {
    json j = {{"sessions", o.sessions},
              {"seconds", o.seconds},
              {"width", o.width},
              {"height", o.height},
              {"aggregate_fps", totalFps},
              {"per_session_fps", fps},
              {"per_session_render_ms_p50", sessionRender},
              {"per_model", perModel},
              {"latency_ms", {{"p50", p50}, {"p95", p95}, {"p99", p99}}},
              {"bytes_per_s", bytes / o.seconds},
              {"codec", o.codec},
              {"video_frames", videoFrames},
              {"video_bytes_per_s", videoBytes / o.seconds},
              {"keyframes", keyframes},
              {"interactive_fraction", frames > 0 ? interactive / frames : 0.0},
              {"render_ms", {{"p50", percentile(render, 50)}, {"p95", percentile(render, 95)}}},
              {"encode_ms", {{"p50", percentile(encode, 50)}, {"p95", percentile(encode, 95)}}},
              {"viewers_per_session", o.viewers},
              {"viewer_fps", {{"min", percentile(viewerFps, 0)}, {"p50", percentile(viewerFps, 50)}}},
              {"errors", errors}};
    if (o.fidelity > 0)
      j["fidelity"] = {{"frames", psnr.size()},
                       {"frame_size", frameSize},
                       {"still_samples", o.fidelitySamples},
                       {"psnr_db", {{"p50", percentile(psnr, 50)}, {"p10", percentile(psnr, 10)}, {"min", percentile(psnr, 0)}}}};
    std::cout << j.dump() << "\n";
  } else {
    std::printf("sessions %d, %.1f s, %ux%u\n", o.sessions, o.seconds, o.width, o.height);
    for (size_t i = 0; i < fps.size(); ++i)
      std::printf("  session %zu%s%s: %.1f fps, render p50 %.1f ms\n", i,
                  o.models.empty() ? "" : " model ", sessions[i]->model().c_str(), fps[i],
                  sessionRender[i]);
    for (const auto& [model, m] : perModel.items())
      std::printf("  model %s: %d sessions, %.1f fps, render %.0f ms per second\n", model.c_str(),
                  m["sessions"].get<int>(), m["fps"].get<double>(), m["render_ms_per_s"].get<double>());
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
    if (o.viewers > 0)
      std::printf("viewers: %d per session, %zu in all; viewer fps p50 %.1f, min %.1f\n", o.viewers,
                  viewerFps.size(), percentile(viewerFps, 50), percentile(viewerFps, 0));
    if (o.fidelity > 0)
      std::printf("fidelity: %zu frames of session 0 (%s, shown at %ux%u) against the %d-sample still of their "
                  "pose: PSNR on the model's pixels p50 %.1f dB, p10 %.1f dB, min %.1f dB\n",
                  psnr.size(), frameSize.c_str(), o.width, o.height, o.fidelitySamples, percentile(psnr, 50),
                  percentile(psnr, 10), percentile(psnr, 0));
    for (auto& e : errors) std::printf("  error: %s\n", e.c_str());
  }
  return errors.empty() ? 0 : 1;
}

json percentiles(const std::vector<double>& v) {
  return {{"p50", percentile(v, 50)}, {"p95", percentile(v, 95)}, {"n", v.size()}};
}

std::vector<std::string> errorsOf(const std::vector<Stats>& all) {
  std::vector<std::string> errors;
  for (const auto& st : all)
    if (!st.error.empty()) errors.push_back(st.error);
  return errors;
}

// --converge: every session's resting-viewer figures, pooled.
int reportConverge(const Options& o, const std::vector<Stats>& all) {
  sss::load::RestFigures f;
  auto append = [](std::vector<double>& to, const std::vector<double>& from) {
    to.insert(to.end(), from.begin(), from.end());
  };
  for (const auto& st : all) {
    if (!st.rest) continue;
    append(f.convergeMs, st.rest->convergeMs);
    append(f.idleUpdateMs, st.rest->idleUpdateMs);
    append(f.refiningUpdateMs, st.rest->refiningUpdateMs);
    append(f.stillRenderMs, st.rest->stillRenderMs);
    append(f.stillEncodeMs, st.rest->stillEncodeMs);
    f.refinementFrames += st.rest->refinementFrames;
    f.cycles += st.rest->cycles;
    f.timeouts += st.rest->timeouts;
    f.stillSamples = st.rest->stillSamples;
  }
  const auto errors = errorsOf(all);
  const double renderEncode = percentile(f.stillRenderMs, 50) + percentile(f.stillEncodeMs, 50);
  const double refining = percentile(f.refiningUpdateMs, 50), idle = percentile(f.idleUpdateMs, 50);
  if (o.json) {
    std::cout << json{{"scenario", "converge"},
                      {"sessions", o.sessions},
                      {"seconds", o.seconds},
                      {"width", o.width},
                      {"height", o.height},
                      {"still_samples", f.stillSamples},
                      {"cycles", f.cycles},
                      {"timeouts", f.timeouts},
                      {"converge_ms", percentiles(f.convergeMs)},
                      {"update_refining_ms", percentiles(f.refiningUpdateMs)},
                      {"update_idle_ms", percentiles(f.idleUpdateMs)},
                      {"still_render_ms", percentiles(f.stillRenderMs)},
                      {"still_encode_ms", percentiles(f.stillEncodeMs)},
                      {"refining_p50_over_render_encode", renderEncode > 0 ? refining / renderEncode : 0.0},
                      {"refinement_frames", f.refinementFrames},
                      {"errors", errors}}
                     .dump()
              << "\n";
  } else {
    std::printf("converge: sessions %d, %.1f s, %ux%u, still_samples %u, %llu cycles (%llu timed out)\n",
                o.sessions, o.seconds, o.width, o.height, f.stillSamples,
                static_cast<unsigned long long>(f.cycles), static_cast<unsigned long long>(f.timeouts));
    std::printf("  last update -> %u-sample still on screen: p50 %.0f ms, p95 %.0f ms (%zu)\n",
                f.stillSamples, percentile(f.convergeMs, 50), percentile(f.convergeMs, 95), f.convergeMs.size());
    std::printf("  update-to-frame while refining: p50 %.0f ms, p95 %.0f ms (%zu); while idle: p50 %.0f ms, "
                "p95 %.0f ms (%zu)\n",
                refining, percentile(f.refiningUpdateMs, 95), f.refiningUpdateMs.size(), idle,
                percentile(f.idleUpdateMs, 95), f.idleUpdateMs.size());
    std::printf("  still render p50 %.1f ms + encode p50 %.1f ms = %.1f ms; refining p50 = %.2f x (render + "
                "encode)\n",
                percentile(f.stillRenderMs, 50), percentile(f.stillEncodeMs, 50), renderEncode,
                renderEncode > 0 ? refining / renderEncode : 0.0);
    for (auto& e : errors) std::printf("  error: %s\n", e.c_str());
  }
  return errors.empty() ? 0 : 1;
}

// --mixed: the draggers' fps without, then with, a resting session refining beside them.
int reportMixed(const Options& o, const std::vector<Stats>& without, const std::vector<Stats>& with) {
  const size_t draggers = without.size();
  std::vector<double> fpsWithout, fpsWith, latencyWithout, latencyWith;
  double sumWithout = 0, sumWith = 0;
  for (size_t i = 0; i < draggers; ++i) {
    fpsWithout.push_back(double(without[i].frames) / o.seconds);
    fpsWith.push_back(double(with[i].frames) / o.seconds);
    sumWithout += fpsWithout.back();
    sumWith += fpsWith.back();
    latencyWithout.insert(latencyWithout.end(), without[i].latencyMs.begin(), without[i].latencyMs.end());
    latencyWith.insert(latencyWith.end(), with[i].latencyMs.begin(), with[i].latencyMs.end());
  }
  const Stats& refiner = with.back();
  const uint64_t refined = refiner.rest ? refiner.rest->refinementFrames : 0;
  auto errors = errorsOf(without);
  for (auto& e : errorsOf(with)) errors.push_back(e);
  const double ratio = sumWithout > 0 ? sumWith / sumWithout : 0.0;
  if (o.json) {
    std::cout << json{{"scenario", "mixed"},
                      {"draggers", draggers},
                      {"seconds", o.seconds},
                      {"width", o.width},
                      {"height", o.height},
                      {"fps_without", fpsWithout},
                      {"fps_with", fpsWith},
                      {"aggregate_fps_without", sumWithout},
                      {"aggregate_fps_with", sumWith},
                      {"fps_ratio", ratio},
                      {"latency_ms_without", percentiles(latencyWithout)},
                      {"latency_ms_with", percentiles(latencyWith)},
                      {"refiner_frames", refiner.frames},
                      {"refiner_refinement_frames", refined},
                      {"errors", errors}}
                     .dump()
              << "\n";
  } else {
    std::printf("mixed: %zu dragging sessions, %.1f s each run, %ux%u\n", draggers, o.seconds, o.width,
                o.height);
    for (size_t i = 0; i < draggers; ++i)
      std::printf("  session %zu: %.1f fps alone, %.1f fps beside a refining session\n", i, fpsWithout[i],
                  fpsWith[i]);
    std::printf("aggregate %.1f fps alone, %.1f fps with the refining one: %.1f %%; latency p50 %.0f -> "
                "%.0f ms, p95 %.0f -> %.0f ms\n",
                sumWithout, sumWith, 100.0 * ratio, percentile(latencyWithout, 50), percentile(latencyWith, 50),
                percentile(latencyWithout, 95), percentile(latencyWith, 95));
    std::printf("the resting session: %llu frames, %llu of them refinements\n",
                static_cast<unsigned long long>(refiner.frames), static_cast<unsigned long long>(refined));
    for (auto& e : errors) std::printf("  error: %s\n", e.c_str());
  }
  return errors.empty() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (auto exitCode = parseOptions(argc, argv, o)) return *exitCode;

  net::io_context ioc;
  beast::error_code ec;
  tcp::resolver resolver(ioc);
  auto endpoints = resolver.resolve(o.host, o.port, ec);
  if (ec) return fail("cannot resolve " + o.host + ": " + ec.message());
  for (const auto& e : endpoints)
    if (!e.endpoint().address().is_loopback())
      return fail("refusing non-loopback address " + e.endpoint().address().to_string() +
                  ": sss-load only loads a local server");

  if (o.scenario == Options::Scenario::Drag) {
    const Run run = runSessions(o, endpoints, {});
    const auto& first = run.sessions.front();
    return reportDrag(o, run.sessions,
                      o.fidelity > 0 ? measureFidelity(o, first->model(), first->stats().fidelity) : FidelityFigures{});
  }
  if (o.scenario == Options::Scenario::Converge)
    return reportConverge(o, runSessions(o, endpoints, std::vector<std::optional<RestMode>>(
                                                           size_t(o.sessions), RestMode::Measure))
                                 .stats());
  // Mixed: the draggers alone, then again with a resting session refining beside them.
  Options draggers = o;
  draggers.sessions = o.sessions - 1;
  const auto without = runSessions(draggers, endpoints, {}).stats();
  std::vector<std::optional<RestMode>> roles(size_t(o.sessions));
  roles.back() = RestMode::Refine;
  const auto with = runSessions(o, endpoints, roles).stats();
  return reportMixed(o, without, with);
}
