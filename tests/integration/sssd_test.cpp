// The real sssd, driven over real sockets. Each fixture starts its own
// server on a free port; ctest runs every case in its own process, so cases never share one.
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>

#include "clients.h"
#include "images.h"
#include "sssd_process.h"

namespace fs = std::filesystem;
using namespace sss::test;
using nlohmann::json;
using namespace std::chrono_literals;

namespace {

// A web root with known files, and a secret beside it that must never be served.
const fs::path& webRoot() {
  static const fs::path root = [] {
    fs::path base = fs::temp_directory_path() / ("sssd_it_" + std::to_string(getpid()));
    fs::remove_all(base);
    fs::create_directories(base / "web" / "sub");
    fs::create_directories(base / "web" / "empty");
    std::ofstream(base / "web" / "index.html") << "<!doctype html><title>sss test</title>";
    std::ofstream(base / "web" / "app.js") << "console.log('sss');";
    std::ofstream(base / "web" / "style.css") << "body { margin: 0 }";
    std::ofstream(base / "web" / "sub" / "data.json") << "{\"ok\":true}";
    std::ofstream(base / "secret.txt") << "TOPSECRET";
    return fs::canonical(base / "web");
  }();
  return root;
}

struct WebRootCleanup {
  ~WebRootCleanup() {
    std::error_code ec;
    fs::remove_all(fs::temp_directory_path() / ("sssd_it_" + std::to_string(getpid())), ec);
  }
} cleanup;

std::vector<std::string> serverArgs(std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {"--web-root", webRoot().string(), "--log-level", "warn"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}


// The fixture: one sssd per test suite (per process under ctest).
class Sssd : public ::testing::Test {
 protected:
  static void start(std::vector<std::string> extra) {
    server_ = std::make_unique<SssdProcess>(serverArgs(std::move(extra)));
  }
  static void SetUpTestSuite() { start({}); }
  static void TearDownTestSuite() { server_.reset(); }

  void SetUp() override {
    ASSERT_TRUE(server_ && server_->ok()) << (server_ ? server_->error() : "not started");
  }
  void TearDown() override {
    // With SSS_VALIDATION=1 every frame passed through the validation layer: it must be quiet.
    if (server_ && server_->ok() && !server_->waitExit(0ms)) {
      auto h = httpGet(port(), "/healthz");
      if (h.ok) {
        EXPECT_EQ(h.json()["validation_messages"], 0) << h.response.body();
      }
    }
  }

  static unsigned short port() { return server_->port(); }

  // Connects, checks the hello, resizes to w x h and waits for that first frame. Unless
  // `interactive`, the session streams full-size frames only (stream.still_after_ms = 0), so
  // that every frame has the requested size; the interactive tests opt in. No refinement
  // (still_samples 1): one frame per state (refinement_test.cpp tests the refined frames).
  static std::optional<json> open(WsClient& c, int w = 160, int h = 90,
                                  std::optional<Frame>* first = nullptr, bool interactive = false) {
    json stream = {{"still_samples", 1}};
    if (!interactive) stream["still_after_ms"] = 0;
    auto hello = c.openSession(w, h, stream, first);
    if (!hello) ADD_FAILURE() << c.error();
    return hello;
  }

  static std::string metrics() { return httpGet(port(), "/metrics").response.body(); }

  static inline std::unique_ptr<SssdProcess> server_;
};

std::optional<Image> frameImage(const Frame& f) { return decodeJpeg(f.jpeg); }

// 40 "é": 80 bytes of valid UTF-8, two bytes a character.
std::string wideText() {
  std::string s;
  for (int i = 0; i < 40; ++i) s += "\xC3\xA9";
  return s;
}

}  // namespace

// ---- WebSocket -------------------------------------------------------------------------------

TEST_F(Sssd, HelloCarriesSessionFullStateAndLimits) {
  WsClient c(port());
  ASSERT_TRUE(c.connect()) << c.error();
  auto m = c.read();
  ASSERT_TRUE(m) << c.error();
  ASSERT_FALSE(m->binary) << "the server speaks first, with a text hello";
  auto hello = m->json();
  EXPECT_EQ(hello["type"], "hello");
  EXPECT_TRUE(hello["session"].is_number_integer());
  auto defaults = httpGet(port(), "/api/params");
  ASSERT_TRUE(defaults.ok) << defaults.error;
  EXPECT_EQ(hello["params"], defaults.json()) << "hello carries the full (default) state";
  EXPECT_EQ(hello["limits"]["max_width"], 1920);
  EXPECT_EQ(hello["limits"]["max_height"], 1080);
  EXPECT_EQ(hello["limits"]["max_fps"], 60);
  EXPECT_EQ(hello["limits"]["max_message_bytes"], 65536);
}

TEST_F(Sssd, ParamsUpdateGivesFrameWithSeqAndDecodableJpegOfRequestedSize) {
  WsClient c(port());
  ASSERT_TRUE(open(c, 320, 180));
  ASSERT_TRUE(c.sendJson(paramsMsg(2, {{"camera", {{"yaw", 25}}}})));
  auto f = c.readFrameWithSeq(2);
  ASSERT_TRUE(f) << c.error();
  EXPECT_EQ(f->header.seq, 2u);
  EXPECT_EQ(f->header.width, 320u);
  EXPECT_EQ(f->header.height, 180u);
  EXPECT_GT(f->header.frame, 0u);
  EXPECT_GT(f->header.renderMs, 0.0f);
  EXPECT_EQ(f->header.payloadBytes, f->jpeg.size());
  auto size = jpegSize(f->jpeg.data(), f->jpeg.size());
  ASSERT_TRUE(size) << "tjDecompressHeader3 rejected the payload";
  EXPECT_EQ(size->first, 320);
  EXPECT_EQ(size->second, 180);
  EXPECT_TRUE(decodeJpeg(f->jpeg));
}

TEST_F(Sssd, DebugViewAndCameraChangeTheImage) {
  WsClient c(port());
  std::optional<Frame> first;
  ASSERT_TRUE(open(c, 160, 90, &first));
  auto base = frameImage(*first);
  ASSERT_TRUE(base);

  ASSERT_TRUE(c.sendJson(paramsMsg(2, {{"debug", {{"view", "depth"}}}})));
  auto depth = c.readFrameWithSeq(2);
  ASSERT_TRUE(depth) << c.error();
  auto depthImg = frameImage(*depth);
  ASSERT_TRUE(depthImg);
  EXPECT_GT(meanAbsDiff(*base, *depthImg), 2.0) << "debug.view=depth looks like the final view";

  ASSERT_TRUE(c.sendJson(paramsMsg(3, {{"debug", {{"view", "final"}}}, {"camera", {{"yaw", 90}}}})));
  auto turned = c.readFrameWithSeq(3);
  ASSERT_TRUE(turned) << c.error();
  auto turnedImg = frameImage(*turned);
  ASSERT_TRUE(turnedImg);
  EXPECT_GT(meanAbsDiff(*base, *turnedImg), 2.0) << "camera.yaw=90 did not change the image";
}

TEST_F(Sssd, SessionStreamsTheComparisonAndRendersAChangeOfCompareAlone) {
  WsClient c(port());
  std::optional<Frame> first;
  ASSERT_TRUE(open(c, 160, 90, &first));
  auto a = frameImage(*first);
  ASSERT_TRUE(a);
  // B: the matte debug view, right of the middle.
  ASSERT_TRUE(c.sendJson(paramsMsg(2, {{"compare", {{"enabled", true}, {"split", 0.5}, {"b", {{"debug", {{"view", "matte"}}}}}}}})));
  auto compared = c.readFrameWithSeq(2);
  ASSERT_TRUE(compared) << c.error();
  auto both = frameImage(*compared);
  ASSERT_TRUE(both);
  EXPECT_LT(meanAbsDiff(*both, *a, 0, 76), 2.0) << "left of the split is not A";
  EXPECT_GT(meanAbsDiff(*both, *a, 84, 160), 10.0) << "right of the split is not B's matte view";
  // Moving the split line alone is a new frame (not "unchanged"), with more of B in it.
  ASSERT_TRUE(c.sendJson(paramsMsg(3, {{"compare", {{"split", 0.25}}}})));
  auto moved = c.readFrameWithSeq(3);
  ASSERT_TRUE(moved) << c.error();
  auto movedImg = frameImage(*moved);
  ASSERT_TRUE(movedImg);
  EXPECT_LT(meanAbsDiff(*movedImg, *a, 0, 36), 2.0);
  EXPECT_GT(meanAbsDiff(*movedImg, *a, 44, 76), 10.0) << "the split did not move";
  EXPECT_LT(meanAbsDiff(*movedImg, *both, 84, 160), 2.0) << "B's side changed with the split";
}

TEST_F(Sssd, ResizeChangesTheFrameSize) {
  WsClient c(port());
  ASSERT_TRUE(open(c, 160, 90));
  for (auto [seq, w, h] : {std::tuple{2u, 240, 136}, std::tuple{3u, 96, 160}}) {
    ASSERT_TRUE(c.sendJson(resizeMsg(seq, w, h)));
    auto f = c.readFrameWithSeq(seq);
    ASSERT_TRUE(f) << c.error();
    EXPECT_EQ(f->header.width, unsigned(w));
    EXPECT_EQ(f->header.height, unsigned(h));
    auto size = jpegSize(f->jpeg.data(), f->jpeg.size());
    ASSERT_TRUE(size);
    EXPECT_EQ(*size, std::pair(w, h));
  }
}

TEST_F(Sssd, QualityAndPing) {
  WsClient c(port());
  ASSERT_TRUE(open(c, 320, 180));
  ASSERT_TRUE(c.sendJson({{"type", "quality"}, {"seq", 2}, {"jpeg", 95}}));
  auto high = c.readFrameWithSeq(2);
  ASSERT_TRUE(high) << c.error();
  ASSERT_TRUE(c.sendJson({{"type", "quality"}, {"seq", 3}, {"jpeg", 10}}));
  auto low = c.readFrameWithSeq(3);
  ASSERT_TRUE(low) << c.error();
  EXPECT_LT(low->jpeg.size(), high->jpeg.size());
  ASSERT_TRUE(c.sendJson({{"type", "ping"}, {"seq", 4}}));
  auto pong = c.readType("pong");
  ASSERT_TRUE(pong) << c.error();
  EXPECT_EQ((*pong)["seq"], 4);
}

TEST_F(Sssd, LatestWinsBurstOfFiftyUpdates) {
  WsClient c(port());
  ASSERT_TRUE(open(c, 160, 90));
  const uint32_t firstSeq = 100, count = 50;
  for (uint32_t i = 0; i < count; ++i)
    ASSERT_TRUE(c.sendJson(paramsMsg(firstSeq + i, {{"camera", {{"yaw", 2.0 * i}}}})));
  const uint32_t lastSeq = firstSeq + count - 1;
  int frames = 0;
  auto last = c.readFrameWithSeq(lastSeq, 60s, &frames);
  ASSERT_TRUE(last) << c.error();
  EXPECT_EQ(last->header.seq, lastSeq);
  EXPECT_LE(frames, 10) << "50 updates should coalesce into far fewer frames";

  // The last frame shows the final state: the same image as a one-shot render of it.
  auto ref = postRender(port(), {{"params", {{"camera", {{"yaw", 2.0 * (count - 1)}}}}},
                                 {"width", 160},
                                 {"height", 90},
                                 {"format", "jpeg"},
                                 {"quality", 80}});
  ASSERT_TRUE(ref.ok) << ref.error;
  ASSERT_EQ(ref.status(), 200u) << ref.response.body();
  auto a = frameImage(*last);
  auto b = decodeJpeg(ref.response.body());
  ASSERT_TRUE(a && b);
  EXPECT_LT(meanAbsDiff(*a, *b), 1.5) << "the last frame does not show the final state";
  EXPECT_GT(metricValue(metrics(), "sssd_updates_coalesced_total"), 0);
}

TEST_F(Sssd, AnimatedLightKeepsRenderingOnTheServerClock) {
  WsClient c(port());
  ASSERT_TRUE(open(c, 160, 90));
  ASSERT_TRUE(c.sendJson(paramsMsg(2, {{"light", {{"animate", true}}}})));
  auto f1 = c.readFrameWithSeq(2);
  ASSERT_TRUE(f1) << c.error();
  // No further messages: frames keep coming, all acknowledging seq 2.
  uint32_t lastFrame = f1->header.frame;
  for (int i = 0; i < 3; ++i) {
    auto f = c.readFrameWithSeq(2, 10s);
    ASSERT_TRUE(f) << c.error();
    EXPECT_EQ(f->header.seq, 2u);
    EXPECT_GT(f->header.frame, lastFrame);
    lastFrame = f->header.frame;
  }
}

TEST_F(Sssd, ErrorPathsAnswerOrCloseAndKeepTheServerUp) {
  {  // schema errors: an error message naming the field; the session stays open
    WsClient c(port());
    ASSERT_TRUE(open(c));
    struct Case {
      json message;
      const char* code;
      const char* field;
      bool offSchema = false;  // breaks ws_client.schema.json too, not only the server's rules
    };
    const Case cases[] = {
        {paramsMsg(5, {{"camera", {{"fovy", "wide"}}}}), "wrong_type", "params.camera.fovy"},
        {paramsMsg(6, {{"nope", 1}}), "unknown_field", "params.nope"},
        {{{"type", "dance"}, {"seq", 7}}, "bad_enum", "type", true},
        {resizeMsg(8, 5000, 90), "out_of_range", "width"},
        {{{"type", "quality"}, {"seq", 9}, {"jpeg", 0}}, "out_of_range", "jpeg", true},
        // The message quotes the value cut to 60 bytes, which once split a character and made
        // building the error message throw (tests/fuzz found it).
        {paramsMsg(11, {{"sss", {{"mode", wideText()}}}}), "bad_enum", "params.sss.mode"},
    };
    for (const auto& k : cases) {
      ASSERT_TRUE(k.offSchema ? c.sendJsonOffSchema(k.message) : c.sendJson(k.message));
      auto e = c.readType("error");
      ASSERT_TRUE(e) << k.message << ": " << c.error();
      EXPECT_EQ((*e)["seq"], k.message["seq"]);
      EXPECT_EQ((*e)["error"]["code"], k.code) << *e;
      EXPECT_EQ((*e)["error"]["field"], k.field) << *e;
      EXPECT_FALSE((*e)["error"]["message"].get<std::string>().empty());
    }
    ASSERT_TRUE(c.sendJson({{"type", "ping"}, {"seq", 10}}));
    auto pong = c.readType("pong");
    ASSERT_TRUE(pong) << "the session should survive schema errors: " << c.error();
    EXPECT_EQ((*pong)["seq"], 10);
  }
  struct CloseCase {
    const char* what;
    std::function<bool(WsClient&)> send;
    websocket::close_code code;
  };
  const CloseCase closes[] = {
      {"non-JSON text", [](WsClient& c) { return c.sendOffSchema("this is not json"); },
       websocket::close_code::bad_payload},
      {"binary", [](WsClient& c) { return c.sendBinary({1, 2, 3}); },
       websocket::close_code::unknown_data},
      {"oversize", [](WsClient& c) { return c.sendOffSchema(std::string(70 * 1024, ' ') + "{}"); },
       websocket::close_code::too_big},
  };
  for (const auto& k : closes) {
    WsClient c(port());
    ASSERT_TRUE(c.connect()) << c.error();
    ASSERT_TRUE(c.readType("hello"));
    ASSERT_TRUE(k.send(c)) << k.what << ": " << c.error();
    auto reason = c.awaitClose();
    ASSERT_TRUE(reason) << k.what << ": no close: " << c.error();
    EXPECT_EQ(reason->code, k.code) << k.what;
    EXPECT_FALSE(reason->reason.empty()) << k.what << " closed without a reason";
  }

  // HTTP errors.
  auto badJson = httpRequest(port(), http::verb::post, "/api/render", "{oops", "application/json");
  EXPECT_EQ(badJson.status(), 400u);
  EXPECT_EQ(badJson.json()["error"]["code"], "bad_json");
  auto badField = postRender(port(), {{"params", {{"camera", {{"fovy", -5}}}}}});
  EXPECT_EQ(badField.status(), 400u);
  EXPECT_EQ(badField.json()["error"]["field"], "params.camera.fovy") << badField.response.body();
  auto tooBig = postRender(port(), {{"width", 99999}});
  EXPECT_EQ(tooBig.status(), 400u);
  EXPECT_EQ(tooBig.json()["error"]["field"], "width");
  auto notJson = httpRequest(port(), http::verb::post, "/api/render", "{}", "text/plain");
  EXPECT_EQ(notJson.status(), 415u);
  EXPECT_EQ(notJson.json()["error"]["code"], "unsupported_media_type");
  auto huge = httpRequest(port(), http::verb::post, "/api/render",
                          "{\"x\":\"" + std::string(200 * 1024, 'a') + "\"}", "application/json");
  EXPECT_EQ(huge.status(), 413u) << huge.error;
  // Bytes that are not UTF-8 are quoted in these errors; they used to make sssd terminate.
  auto badUtf8 = httpRequest(port(), http::verb::post, "/api/render", "{\"blur\xA2\":1}",
                             "application/json");
  EXPECT_EQ(badUtf8.status(), 400u) << badUtf8.error;
  EXPECT_EQ(badUtf8.json()["error"]["code"], "bad_json");
  auto badType = httpRequest(port(), http::verb::post, "/api/render", "{}", "text/\xFF");
  EXPECT_EQ(badType.status(), 415u) << badType.error;
  // HEAD gets headers only, errors included.
  auto head = rawHttp(port(), "HEAD /no-such-file HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(head.rfind("HTTP/1.1 404", 0), 0u) << head.substr(0, 80);
  EXPECT_EQ(head.find("\r\n\r\n"), head.size() - 4) << "HEAD answered with a body: " << head;
  auto garbage = rawHttp(port(), "NOT HTTP AT ALL\r\n\r\n");
  EXPECT_EQ(garbage.rfind("HTTP/1.1 400", 0), 0u) << garbage.substr(0, 80);
  auto bigHeader =
      rawHttp(port(), "GET / HTTP/1.1\r\nHost: x\r\nX-Big: " + std::string(20000, 'a') + "\r\n\r\n");
  EXPECT_EQ(bigHeader.rfind("HTTP/1.1 431", 0), 0u) << bigHeader.substr(0, 80);

  // Still up: a fresh session gets a frame, and the server is healthy.
  WsClient after(port());
  ASSERT_TRUE(open(after, 160, 90));
  auto health = httpGet(port(), "/healthz");
  ASSERT_TRUE(health.ok);
  EXPECT_EQ(health.json()["status"], "ok");
  EXPECT_GT(metricValue(metrics(), "sssd_protocol_errors_total"), 4);
}

// ---- HTTP ------------------------------------------------------------------------------------

TEST_F(Sssd, HttpRendersJpegAndPng) {
  auto jpeg = postRender(port(), {{"params", {{"camera", {{"yaw", 30}}}}},
                                  {"width", 320},
                                  {"height", 180},
                                  {"format", "jpeg"},
                                  {"quality", 85}});
  ASSERT_TRUE(jpeg.ok) << jpeg.error;
  ASSERT_EQ(jpeg.status(), 200u) << jpeg.response.body();
  EXPECT_EQ(jpeg.response[http::field::content_type], "image/jpeg");
  auto j = decodeJpeg(jpeg.response.body());
  ASSERT_TRUE(j);
  EXPECT_EQ(j->width, 320);
  EXPECT_EQ(j->height, 180);

  auto png = postRender(port(), {{"width", 200}, {"height", 120}, {"format", "png"}});
  ASSERT_TRUE(png.ok) << png.error;
  ASSERT_EQ(png.status(), 200u) << png.response.body();
  EXPECT_EQ(png.response[http::field::content_type], "image/png");
  const auto& body = png.response.body();
  auto p = decodePng(reinterpret_cast<const uint8_t*>(body.data()), body.size());
  ASSERT_TRUE(p);
  EXPECT_EQ(p->width, 200);
  EXPECT_EQ(p->height, 120);
}

TEST_F(Sssd, HttpRenderComparesAAndBInOneImage) {
  // PNG: lossless, so each half is exactly what that side renders alone.
  auto renderPng = [&](const json& params) {
    auto r = postRender(port(), {{"params", params}, {"width", 200}, {"height", 120}, {"format", "png"}});
    EXPECT_TRUE(r.ok) << r.error;
    EXPECT_EQ(r.status(), 200u) << r.response.body();
    const auto& body = r.response.body();
    return decodePng(reinterpret_cast<const uint8_t*>(body.data()), body.size());
  };
  const json b = {{"sss", {{"enabled", false}}}, {"skin", {{"fitzpatrick", 5}}}};
  auto both = renderPng({{"compare", {{"enabled", true}, {"split", 0.4}, {"b", b}}}});
  auto a = renderPng(json::object());
  auto bAlone = renderPng(b);
  ASSERT_TRUE(both && a && bAlone);
  EXPECT_EQ(meanAbsDiff(*both, *a, 0, 80), 0.0) << "left of the split is not A";
  EXPECT_EQ(meanAbsDiff(*both, *bAlone, 80, 200), 0.0) << "right of the split is not B";
  EXPECT_GT(meanAbsDiff(*a, *bAlone, 80, 200), 2.0) << "A and B look alike: the test proves nothing";
}

TEST_F(Sssd, DefaultsAndSchemaEndpoints) {
  auto defaults = httpGet(port(), "/api/params");
  ASSERT_TRUE(defaults.ok) << defaults.error;
  EXPECT_EQ(defaults.status(), 200u);
  EXPECT_EQ(defaults.response[http::field::content_type], "application/json");
  auto d = defaults.json();
  EXPECT_EQ(d["camera"]["fovy"], 30.0);
  EXPECT_EQ(d["sss"]["enabled"], true);
  EXPECT_EQ(d["light"]["animate"], false);

  auto schema = httpGet(port(), "/api/params/schema");
  ASSERT_TRUE(schema.ok) << schema.error;
  EXPECT_EQ(schema.status(), 200u);
  auto s = schema.json();
  EXPECT_TRUE(s.contains("properties")) << schema.response.body().substr(0, 200);
  EXPECT_TRUE(s["properties"].contains("camera"));

  auto health = httpGet(port(), "/healthz");
  ASSERT_TRUE(health.ok);
  auto h = health.json();
  EXPECT_EQ(h["status"], "ok");
  EXPECT_FALSE(h["device"].get<std::string>().empty());
  EXPECT_TRUE(h["sessions"].is_number_integer());
}

TEST_F(Sssd, StaticFilesAndPathTraversal) {
  struct Ok {
    const char* target;
    const char* type;
    const char* contains;
  };
  for (const auto& k : {Ok{"/", "text/html; charset=utf-8", "sss test"},
                        Ok{"/index.html", "text/html; charset=utf-8", "sss test"},
                        Ok{"/app.js", "text/javascript; charset=utf-8", "console.log"},
                        Ok{"/style.css", "text/css; charset=utf-8", "margin"},
                        Ok{"/sub/data.json", "application/json", "ok"}}) {
    auto r = httpGet(port(), k.target);
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_EQ(r.status(), 200u) << k.target;
    EXPECT_EQ(r.response[http::field::content_type], k.type) << k.target;
    EXPECT_NE(r.response.body().find(k.contains), std::string::npos) << k.target;
  }
  const std::string secret = (webRoot().parent_path() / "secret.txt").string();
  const std::vector<std::string> hostile = {
      "/../secret.txt", "/%2e%2e/secret.txt", "/%2E%2E/secret.txt", "/%2e%2e%2fsecret.txt",
      "/sub/../../secret.txt", "/sub/%2e%2e/%2e%2e/secret.txt", "/..\\secret.txt",
      "/..%5csecret.txt", "/sub\\..\\..\\secret.txt", "/.%2e/secret.txt", secret,
      "/" + secret, "http://127.0.0.1/../secret.txt", "/sub", "/sub/", "/empty/",
      "/%252e%252e/secret.txt", "/.hidden", "/missing.html"};
  for (const auto& target : hostile) {
    auto raw = rawHttp(port(), "GET " + target + " HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
    EXPECT_EQ(raw.rfind("HTTP/1.1 404", 0), 0u) << target << " -> " << raw.substr(0, 40);
    EXPECT_EQ(raw.find("TOPSECRET"), std::string::npos) << target;
  }
}

TEST_F(Sssd, MetricsCountersMove) {
  const std::string before = metrics();
  for (const char* series :
       {"sssd_sessions", "sssd_frames_rendered_total", "sssd_frames_sent_total",
        "sssd_frames_dropped_total", "sssd_bytes_sent_total", "sssd_render_seconds_count",
        "sssd_encode_seconds_count", "sssd_validation_messages"})
    EXPECT_GE(metricValue(before, series), 0) << series << " missing";
  {
    WsClient c(port());
    ASSERT_TRUE(open(c, 160, 90));
    ASSERT_TRUE(c.sendJson(paramsMsg(2, {{"camera", {{"yaw", 10}}}})));
    ASSERT_TRUE(c.readFrameWithSeq(2));
  }
  ASSERT_TRUE(httpGet(port(), "/healthz").ok);
  const std::string after = metrics();
  for (const char* series : {"sssd_frames_rendered_total", "sssd_frames_sent_total",
                             "sssd_bytes_sent_total", "sssd_render_seconds_count",
                             "sssd_encode_seconds_count", "sssd_sessions_opened_total"})
    EXPECT_GT(metricValue(after, series), metricValue(before, series)) << series;
  const std::string health = "sssd_http_requests_total{route=\"/healthz\",status=\"200\"}";
  EXPECT_GT(metricValue(after, health), std::max(0.0, metricValue(before, health)));
  EXPECT_EQ(metricValue(after, "sssd_validation_messages"), 0);
}

// ---- Limits ----------------------------------------------------------------------------------

class SssdTwoSessions : public Sssd {
 protected:
  static void SetUpTestSuite() { start({"--max-sessions", "2"}); }
};

TEST_F(SssdTwoSessions, UpgradeBeyondMaxSessionsIs503WithJson) {
  WsClient a(port()), b(port());
  ASSERT_TRUE(a.connect()) << a.error();
  ASSERT_TRUE(a.readType("hello"));
  ASSERT_TRUE(b.connect()) << b.error();
  ASSERT_TRUE(b.readType("hello"));

  WsClient c(port());
  EXPECT_FALSE(c.connect());
  ASSERT_TRUE(c.rejected()) << c.error();
  EXPECT_EQ(c.rejected()->result_int(), 503u);
  EXPECT_FALSE(c.rejected()->at(http::field::retry_after).empty());
  auto body = json::parse(c.rejected()->body());
  EXPECT_EQ(body["error"]["code"], "too_many_sessions");
  EXPECT_NE(body["error"]["message"].get<std::string>().find("max-sessions"), std::string::npos);
  EXPECT_GE(metricValue(metrics(), "sssd_sessions_rejected_total"), 1);

  // Closing one frees its slot (once the server has torn the session down).
  a.close();
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  bool admitted = false;
  while (!admitted && std::chrono::steady_clock::now() < deadline) {
    if (httpGet(port(), "/healthz").json()["sessions"] >= 2) {
      std::this_thread::sleep_for(20ms);  // polling an observable: the session count
      continue;
    }
    WsClient d(port());
    admitted = d.connect() && d.readType("hello").has_value();
  }
  EXPECT_TRUE(admitted);
}

class SssdStallTimeout : public Sssd {
 protected:
  static void SetUpTestSuite() { start({"--stall-timeout", "5"}); }
};

TEST_F(SssdStallTimeout, ClientThatNeverReadsKeepsMemoryBoundedAndIsClosed) {
  WsClient slow(port());
  ASSERT_TRUE(slow.connect("/ws", 4096)) << slow.error();
  // Never read. Ask for big frames (quality 100) that render continuously (animated light),
  // and keep sending camera updates the way a stuck tab with a live mouse would.
  ASSERT_TRUE(slow.sendJson(resizeMsg(1, 640, 360)));
  ASSERT_TRUE(slow.sendJson({{"type", "quality"}, {"seq", 2}, {"jpeg", 100}}));
  ASSERT_TRUE(slow.sendJson(paramsMsg(3, {{"light", {{"animate", true}}}})));
  uint32_t seq = 4;
  auto keepSending = [&](std::chrono::milliseconds period) {
    const auto until = std::chrono::steady_clock::now() + period;
    while (std::chrono::steady_clock::now() < until) {
      const uint32_t s = seq++;
      if (!slow.sendJson(paramsMsg(s, {{"camera", {{"yaw", double(s % 360) - 180}}}}), 1s)) return false;
      std::this_thread::sleep_for(50ms);  // the client's own 20 Hz update rate
    }
    return true;
  };
  auto rendered = [&] { return metricValue(metrics(), "sssd_frames_rendered_total"); };

  // Await the event: the socket buffers are full and the session stops rendering. Halted means
  // no frame over three periods in a row: one render may take longer than 600 ms on a loaded
  // machine or in a sanitizer build, which is no halt.
  double before = rendered();
  int quietPeriods = 0;
  const auto fillDeadline = std::chrono::steady_clock::now() + 30s;
  while (quietPeriods < 3 && std::chrono::steady_clock::now() < fillDeadline) {
    ASSERT_TRUE(keepSending(600ms)) << slow.error();
    const double now = rendered();
    quietPeriods = now == before ? quietPeriods + 1 : 0;
    before = now;
  }
  const bool halted = quietPeriods >= 3;
  ASSERT_TRUE(halted) << "rendering never stopped for a client that reads nothing";

  const long rss1 = server_->rssKiB();
  const double rendered1 = rendered();
  ASSERT_TRUE(keepSending(2000ms)) << slow.error();
  const long rss2 = server_->rssKiB();
  const double rendered2 = rendered();
  EXPECT_GT(rss1, 0);
  EXPECT_LT(rss2 - rss1, 8 * 1024) << "RSS grew from " << rss1 << " to " << rss2 << " KiB";
  EXPECT_LE(rendered2 - rendered1, 1) << "a client that reads nothing must not get frames";

  // The stalled client is closed after --stall-timeout, while it is still sending.
  const auto deadline = std::chrono::steady_clock::now() + 15s;
  while (metricValue(metrics(), "sssd_sessions_stalled_total") < 1 &&
         std::chrono::steady_clock::now() < deadline)
    if (!keepSending(200ms)) break;  // the server has closed us
  const auto deadline2 = std::chrono::steady_clock::now() + 5s;
  while (metricValue(metrics(), "sssd_sessions_stalled_total") < 1 &&
         std::chrono::steady_clock::now() < deadline2)
    std::this_thread::sleep_for(50ms);  // polling an observable: the metric
  EXPECT_GE(metricValue(metrics(), "sssd_sessions_stalled_total"), 1);

  WsClient other(port());
  EXPECT_TRUE(open(other, 160, 90));
}

class SssdTinyRenderQueue : public Sssd {
 protected:
  static void SetUpTestSuite() { start({"--http-queue", "1"}); }
};

TEST_F(SssdTinyRenderQueue, FullRenderQueueIs503WithRetryAfter) {
  // Twelve clients at once, one render slot waiting: most must be told to come back later.
  constexpr int kClients = 12;
  std::vector<HttpResult> results(kClients);
  std::vector<std::thread> threads;
  for (int i = 0; i < kClients; ++i)
    threads.emplace_back([&, i] {
      results[i] = postRender(port(), {{"width", 1280}, {"height", 720},
                                       {"params", {{"camera", {{"yaw", i}}}}}});
    });
  for (auto& t : threads) t.join();
  int ok = 0, busy = 0;
  for (const auto& r : results) {
    ASSERT_TRUE(r.ok) << r.error;
    if (r.status() == 200) {
      ++ok;
      EXPECT_TRUE(decodeJpeg(r.response.body()));
    } else {
      ASSERT_EQ(r.status(), 503u) << r.response.body();
      ++busy;
      EXPECT_FALSE(r.response[http::field::retry_after].empty());
      EXPECT_EQ(r.json()["error"]["code"], "render_queue_full");
    }
  }
  EXPECT_GE(ok, 1);
  EXPECT_GE(busy, 1);
  EXPECT_GE(metricValue(metrics(), "sssd_http_requests_total{route=\"/api/render\",status=\"503\"}"),
            busy);
  // Still serving: the next request renders.
  auto after = postRender(port(), {{"width", 160}, {"height", 90}});
  EXPECT_EQ(after.status(), 200u) << after.response.body();
}

class SssdShutdown : public Sssd {};

TEST_F(SssdShutdown, SecondSigtermClosesSessionsWith1001AndExitsZero) {
  WsClient c(port());
  ASSERT_TRUE(open(c, 160, 90));
  ASSERT_TRUE(c.sendJson(paramsMsg(2, {{"camera", {{"yaw", 5}}}})));
  // The first SIGTERM drains (drain_test.cpp): the session would stream on. Once the drain is
  // seen, the second one stops at once, as a single SIGTERM did before drains.
  server_->signal(SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (httpGet(port(), "/readyz").json()["draining"] != true && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(20ms);  // polling an observable: the drain
  EXPECT_FALSE(c.closed());
  server_->signal(SIGTERM);
  auto reason = c.awaitClose(15s);
  ASSERT_TRUE(reason) << "no close frame: " << c.error();
  EXPECT_EQ(reason->code, websocket::close_code::going_away);
  EXPECT_EQ(std::string(reason->reason), "going away");
  auto code = server_->waitExit(15s);
  ASSERT_TRUE(code) << "sssd did not exit: " << server_->error();
  EXPECT_EQ(*code, 0);
}

class SssdShutdownWithHttpRenders : public Sssd {};

TEST_F(SssdShutdownWithHttpRenders, SigtermFinishesQueuedRendersFirst) {
  // Two big renders: one on the renderer, one waiting in its queue.
  std::vector<HttpResult> results(2);
  std::vector<std::thread> threads;
  for (int i = 0; i < 2; ++i)
    threads.emplace_back([&, i] {
      results[i] = postRender(port(), {{"width", 1280}, {"height", 720},
                                       {"params", {{"camera", {{"yaw", 10 * i}}}}}});
    });
  // Await the event: a render is queued behind the one in flight. SIGTERM goes the moment it is
  // seen (a 720p render takes about 0.1 s here): asking /metrics again first could find the
  // queue already empty, and the signal would then come after both renders had started.
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  double queued = 0;
  while ((queued = metricValue(metrics(), "sssd_render_queue_depth")) < 1 &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(5ms);  // polling an observable: the queue depth
  server_->signal(SIGTERM);
  EXPECT_GE(queued, 1) << "no render was ever seen waiting behind the one in flight";
  for (auto& t : threads) t.join();
  for (const auto& r : results) {
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_EQ(r.status(), 200u) << r.response.body();
    EXPECT_TRUE(decodeJpeg(r.response.body()));
  }
  auto code = server_->waitExit(15s);
  ASSERT_TRUE(code) << "sssd did not exit: " << server_->error();
  EXPECT_EQ(*code, 0);
}

// ---- Streaming policy ----------------------------------------------------------------------

TEST_F(Sssd, DragStreamsReducedFramesThenOneFullSizeStill) {
  WsClient c(port());
  ASSERT_TRUE(open(c, 320, 180, nullptr, /*interactive=*/true));
  std::this_thread::sleep_for(400ms);  // a lone update, not part of an interaction
  ASSERT_TRUE(c.sendJson(paramsMsg(2, {{"stream", {{"interactive_scale", 0.25}, {"interactive_quality", 40},
                                                   {"still_after_ms", 300}}}})));
  // How frames are streamed does not change what they show: no frame for it.
  auto unchanged = c.readType("unchanged");
  ASSERT_TRUE(unchanged) << c.error();
  EXPECT_EQ((*unchanged)["seq"], 2);
  // A drag: 25 camera updates at 60 Hz.
  const uint32_t first = 10, count = 25;
  for (uint32_t i = 0; i < count; ++i) {
    ASSERT_TRUE(c.sendJson(paramsMsg(first + i, {{"camera", {{"yaw", 1.0 * i}}}})));
    std::this_thread::sleep_for(16ms);
  }
  const uint32_t last = first + count - 1;
  // Frames during the drag are reduced and flagged; they are shown at the full view size.
  int interactive = 0;
  std::optional<Frame> still;
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while (!still && std::chrono::steady_clock::now() < deadline) {
    auto f = c.readFrameWithSeq(first, 10s);
    ASSERT_TRUE(f) << c.error();
    EXPECT_EQ(f->header.viewWidth, 320u);
    EXPECT_EQ(f->header.viewHeight, 180u);
    if (f->header.interactive()) {
      ++interactive;
      EXPECT_EQ(f->header.width, 80u);
      EXPECT_EQ(f->header.height, 45u);
      auto size = jpegSize(f->jpeg.data(), f->jpeg.size());
      ASSERT_TRUE(size);
      EXPECT_EQ(*size, std::pair(80, 45));
    } else {
      still = f;
    }
  }
  EXPECT_GT(interactive, 0) << "no reduced frame while the camera was being dragged";
  ASSERT_TRUE(still) << "no full-size frame after the drag";
  EXPECT_EQ(still->header.seq, last) << "the still frame must show the final state";
  EXPECT_EQ(still->header.width, 320u);
  EXPECT_EQ(still->header.height, 180u);
  // ...and nothing more once it is there.
  auto extra = c.read(1500ms);
  EXPECT_FALSE(extra && extra->binary) << "a frame followed the still without any update";
  EXPECT_GT(metricValue(metrics(), "sssd_frames_interactive_total"), 0);

  // The still shows the final state: the same image as a one-shot render of it.
  auto ref = postRender(port(), {{"params", {{"camera", {{"yaw", 1.0 * (count - 1)}}}}},
                                 {"width", 320}, {"height", 180}, {"format", "jpeg"}, {"quality", 80}});
  ASSERT_EQ(ref.status(), 200u) << ref.response.body();
  auto a = frameImage(*still);
  auto b = decodeJpeg(ref.response.body());
  ASSERT_TRUE(a && b);
  EXPECT_LT(meanAbsDiff(*a, *b), 1.5);
}

TEST_F(Sssd, ALoneUpdateRendersFullSizeAtOnce) {
  WsClient c(port());
  ASSERT_TRUE(open(c, 320, 180, nullptr, /*interactive=*/true));
  std::this_thread::sleep_for(400ms);  // well past still_after_ms (150) since the resize
  ASSERT_TRUE(c.sendJson(paramsMsg(2, {{"camera", {{"yaw", 12}}}})));
  auto f = c.readFrameWithSeq(2);
  ASSERT_TRUE(f) << c.error();
  EXPECT_FALSE(f->header.interactive());
  EXPECT_EQ(f->header.width, 320u);
  auto extra = c.read(1000ms);
  EXPECT_FALSE(extra && extra->binary) << "a lone update got a second frame";
}

TEST_F(Sssd, NothingIsRenderedWhenNothingChanged) {
  WsClient c(port());
  ASSERT_TRUE(open(c, 160, 90));
  ASSERT_TRUE(c.sendJson(paramsMsg(2, {{"camera", {{"yaw", 30}}}})));
  ASSERT_TRUE(c.readFrameWithSeq(2));
  const double rendered = metricValue(metrics(), "sssd_frames_rendered_total");
  const double skipped = metricValue(metrics(), "sssd_renders_skipped_total");
  // The same value again, the same size again, and an empty patch: no state changes. Each is
  // answered by an "unchanged" message instead of a frame.
  int seq = 3;
  for (const json& m : {paramsMsg(3, {{"camera", {{"yaw", 30}}}}), resizeMsg(4, 160, 90), paramsMsg(5, json::object())}) {
    ASSERT_TRUE(c.sendJson(m));
    auto reply = c.read(10s);
    ASSERT_TRUE(reply) << c.error();
    ASSERT_FALSE(reply->binary) << "a frame was rendered for an unchanged state (seq " << seq << ")";
    EXPECT_EQ(reply->json()["type"], "unchanged");
    EXPECT_EQ(reply->json()["seq"], seq++);
  }
  EXPECT_EQ(metricValue(metrics(), "sssd_frames_rendered_total"), rendered);
  EXPECT_GE(metricValue(metrics(), "sssd_renders_skipped_total"), skipped + 3);
  // A real change renders again.
  ASSERT_TRUE(c.sendJson(paramsMsg(6, {{"camera", {{"yaw", 31}}}})));
  ASSERT_TRUE(c.readFrameWithSeq(6));
}

TEST_F(Sssd, MetricsReportPerPassTimesAndTargetMemory) {
  WsClient c(port());
  ASSERT_TRUE(open(c, 160, 90));
  ASSERT_TRUE(c.sendJson(paramsMsg(2, {{"bloom", {{"intensity", 0.7}}}})));  // post only
  ASSERT_TRUE(c.readFrameWithSeq(2));
  const std::string m = metrics();
  for (const char* pass : {"gbuffer", "sss_h", "sss_v", "composite", "readback"})
    EXPECT_GT(metricValue(m, std::string("sssd_pass_gpu_seconds_count{pass=\"") + pass + "\"}"), 0) << pass;
  EXPECT_GT(metricValue(m, "sssd_scenes_reused_total"), 0) << "a bloom-only change re-rendered the G-buffer";
  EXPECT_GT(metricValue(m, "sssd_render_target_bytes"), 160 * 90 * 8);
  EXPECT_GT(metricValue(m, "sssd_send_seconds_count"), 0);
  EXPECT_GT(metricValue(m, "sssd_queue_seconds_count"), 0);
}
