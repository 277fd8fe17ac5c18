// The interactive frames as VP8 video (docs/video.md). The stream sssd sends is decoded here with
// libvpx (server/tools/vp8_decoder.h), as a browser's WebCodecs would: every access unit must
// decode, keyframes come where the protocol says, and a delta frame never follows a skipped one.
#include <gtest/gtest.h>

#include "clients.h"
#include "images.h"
#include "sssd_process.h"
#include "vp8_decoder.h"

using namespace sss::test;
using sss::server::FrameHeader;
using nlohmann::json;
using namespace std::chrono_literals;

namespace {

constexpr int kWidth = 320, kHeight = 180;


// The next binary frame (text replies skipped); nullopt on timeout.
std::optional<Frame> nextFrame(WsClient& c, std::chrono::milliseconds timeout = 30s) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    auto m = c.read(std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now()));
    if (!m) return std::nullopt;
    if (!m->binary) continue;
    const std::span<const uint8_t> bytes(reinterpret_cast<const uint8_t*>(m->data.data()), m->data.size());
    auto h = sss::server::decodeFrameHeader(bytes);
    if (!h) return std::nullopt;
    return Frame{*h, std::vector<uint8_t>(bytes.end() - h->payloadBytes, bytes.end())};
  }
  return std::nullopt;
}

Image toImage(const sss::bench::DecodedPicture& p) {
  Image image{int(p.width), int(p.height), {}};
  image.rgb.reserve(size_t(p.width) * p.height * 3);
  for (size_t i = 0; i < p.rgba.size(); i += 4) image.rgb.insert(image.rgb.end(), &p.rgba[i], &p.rgba[i] + 3);
  return image;
}

// A session at 320x180 that asked for VP8 and animates the light, so every frame after the
// first (a JPEG: no codec asked yet) is video, with no timing involved.
class VideoSession {
 public:
  explicit VideoSession(unsigned short port) : c(port) {}
  ::testing::AssertionResult open() {
    if (!c.connect()) return ::testing::AssertionFailure() << "connect: " << c.error();
    auto hello = c.readType("hello");
    if (!hello) return ::testing::AssertionFailure() << "no hello";
    this->hello = *hello;
    auto first = c.readFrameWithSeq(0);
    if (!first || first->header.codec() != FrameHeader::kCodecJpeg)
      return ::testing::AssertionFailure() << "the first frame is not a JPEG";
    c.sendJson({{"type", "resize"}, {"seq", 1}, {"width", kWidth}, {"height", kHeight}});
    c.sendJson({{"type", "codec"}, {"seq", 2}, {"codec", "vp8"}});
    // still_after_ms 0: no reduced interactive frames, so sizes do not depend on timing.
    c.sendJson(paramsMsg(3, {{"light", {{"animate", true}}}, {"stream", {{"still_after_ms", 0}}}}));
    return ::testing::AssertionSuccess();
  }
  // The next video frame, decoded; fails the test on a JPEG in between or a decode error.
  std::optional<Frame> video(sss::bench::DecodedPicture* picture = nullptr) {
    for (int i = 0; i < 20; ++i) {
      auto f = nextFrame(c);
      if (!f) return std::nullopt;
      if (f->header.codec() == FrameHeader::kCodecJpeg && f->header.seq < 3) continue;  // before the codec
      EXPECT_EQ(f->header.codec(), FrameHeader::kCodecVp8) << "frame " << f->header.frame;
      if (!f->header.video()) return std::nullopt;
      if (!seenKeyframe && !f->header.keyframe()) {
        ADD_FAILURE() << "the first video frame (" << f->header.frame << ") is not a keyframe";
        return std::nullopt;
      }
      seenKeyframe = true;
      sss::bench::DecodedPicture p;
      EXPECT_TRUE(decoder.decode(f->jpeg, p)) << decoder.error();
      EXPECT_EQ(p.width, f->header.width);
      EXPECT_EQ(p.height, f->header.height);
      if (picture) *picture = std::move(p);
      return f;
    }
    return std::nullopt;
  }

  WsClient c;
  json hello;
  sss::bench::Vp8Decoder decoder;
  bool seenKeyframe = false;
};

class Video : public ::testing::Test {
 protected:
  static void start(std::vector<std::string> args, SssdProcess::Options options = {}) {
    std::vector<std::string> a = {"--log-level", "warn"};
    a.insert(a.end(), args.begin(), args.end());
    server_ = std::make_unique<SssdProcess>(a, options);
  }
  static void TearDownTestSuite() { server_.reset(); }
  void SetUp() override { ASSERT_TRUE(server_ && server_->ok()) << (server_ ? server_->error() : ""); }
  static inline std::unique_ptr<SssdProcess> server_;
};

class VideoStream : public Video {
 protected:
  static void SetUpTestSuite() { start({"--keyframe-interval", "6"}); }
};

}  // namespace

TEST_F(VideoStream, HelloOffersVp8AndTheStreamDecodesFromAKeyframe) {
  auto metrics = [&] { return httpGet(server_->port(), "/metrics").response.body(); };
  const std::string before = metrics();
  VideoSession s(server_->port());
  ASSERT_TRUE(s.open());
  EXPECT_EQ(s.hello["codecs"], json::array({"vp8", "jpeg"}));
  EXPECT_EQ(s.hello["limits"]["keyframe_interval"], 6);
  sss::bench::DecodedPicture first, later;
  auto f1 = s.video(&first);
  ASSERT_TRUE(f1);
  EXPECT_TRUE(f1->header.keyframe());
  EXPECT_EQ(f1->header.width, unsigned(kWidth));
  // The decoded picture is the head, not a blank or broken frame: compare with a JPEG still of
  // the same session taken once the light stops.
  uint64_t previous = f1->header.frame;
  int deltas = 0, keyframes = 1;
  size_t videoBytes = f1->jpeg.size();
  for (int i = 0; i < 8; ++i) {
    auto f = s.video(&later);
    ASSERT_TRUE(f);
    EXPECT_GT(f->header.frame, previous);
    previous = f->header.frame;
    (f->header.keyframe() ? keyframes : deltas) += 1;
    videoBytes += f->jpeg.size();
  }
  EXPECT_GT(deltas, 4) << "a stream of an animated light should be mostly delta frames";
  // --keyframe-interval 6: 9 frames hold at least one more keyframe.
  EXPECT_GE(keyframes, 2);
  // /metrics counts what was sent (at least what this client read: frames may be in flight).
  const std::string after = metrics();
  auto grew = [&](const char* name) { return metricValue(after, name) - metricValue(before, name); };
  EXPECT_GE(grew("sssd_video_frames_total"), 9.0);
  EXPECT_GE(grew("sssd_video_keyframes_total"), double(keyframes));
  EXPECT_GE(grew("sssd_video_bytes_total"), double(videoBytes));
  // The light stops: the still that follows is a JPEG again (what a person studies).
  ASSERT_TRUE(s.c.sendJson(paramsMsg(4, {{"light", {{"animate", false}}}})));
  std::optional<Frame> still;
  for (int i = 0; i < 10 && !(still && still->header.seq >= 4 && still->header.codec() == 0); ++i)
    still = nextFrame(s.c);
  ASSERT_TRUE(still && still->header.codec() == FrameHeader::kCodecJpeg) << "no JPEG still after the animation";
  const auto stillImage = decodeJpeg(still->jpeg);
  ASSERT_TRUE(stillImage);
  // The light moved a little between the last video frame and the still; a broken decode
  // (wrong planes, garbage references) is no closer to the still than a flat grey picture is.
  const Image grey{stillImage->width, stillImage->height,
                   std::vector<uint8_t>(stillImage->rgb.size(), 128)};
  const double video = meanAbsDiff(*stillImage, toImage(later)), flat = meanAbsDiff(*stillImage, grey);
  EXPECT_LT(video, 0.5 * flat) << "the decoded video does not look like the still (" << video
                               << " against " << flat << " for a flat grey picture)";
}

TEST_F(VideoStream, ResizeAndRequestBringAKeyframe) {
  VideoSession s(server_->port());
  ASSERT_TRUE(s.open());
  ASSERT_TRUE(s.video());
  ASSERT_TRUE(s.video());
  ASSERT_TRUE(s.c.sendJson({{"type", "resize"}, {"seq", 5}, {"width", 240}, {"height", 136}}));
  // Frames of the old size may still be in flight; the first of the new size is a keyframe.
  std::optional<Frame> f;
  for (int i = 0; i < 6 && !(f && f->header.width == 240); ++i) f = s.video();
  ASSERT_TRUE(f && f->header.width == 240);
  EXPECT_TRUE(f->header.keyframe()) << "the first frame after a resize must be a keyframe";
  EXPECT_EQ(f->header.height, 136u);

  // Skip to just after a keyframe, then ask: one of the next frames (those already encoding are
  // deltas) is a keyframe, earlier than the interval of 6 would bring one.
  for (int i = 0; i < 8 && f && !f->header.keyframe(); ++i) f = s.video();
  ASSERT_TRUE(f && f->header.keyframe());
  ASSERT_TRUE(s.c.sendJson({{"type", "keyframe"}, {"seq", 6}}));
  int untilKeyframe = 0;
  do {
    f = s.video();
    ASSERT_TRUE(f);
    ++untilKeyframe;
  } while (!f->header.keyframe() && untilKeyframe < 10);
  EXPECT_LE(untilKeyframe, 3) << "the requested keyframe came only after " << untilKeyframe << " frames";
}

TEST_F(VideoStream, CodecMessageErrorsNameTheField) {
  VideoSession s(server_->port());
  ASSERT_TRUE(s.c.connect());
  ASSERT_TRUE(s.c.readType("hello"));
  ASSERT_TRUE(s.c.sendJsonOffSchema({{"type", "codec"}, {"seq", 1}, {"codec", "h265"}}));
  auto e = s.c.readType("error");
  ASSERT_TRUE(e);
  EXPECT_EQ((*e)["error"]["field"], "codec");
  EXPECT_NE((*e)["error"]["message"].get<std::string>().find("vp8, jpeg"), std::string::npos);
  ASSERT_TRUE(s.c.sendJsonOffSchema({{"type", "codec"}, {"seq", 2}, {"codec", "vp8"}, {"quality", 0}}));
  e = s.c.readType("error");
  ASSERT_TRUE(e);
  EXPECT_EQ((*e)["error"]["field"], "quality");
  ASSERT_TRUE(s.c.sendJsonOffSchema({{"type", "codec"}, {"seq", 3}, {"codec", "vp8"}, {"bitrate_kbps", 10}}));
  e = s.c.readType("error");
  ASSERT_TRUE(e);
  EXPECT_EQ((*e)["error"]["field"], "bitrate_kbps");
  // A valid choice while resting changes no picture: answered "unchanged".
  ASSERT_TRUE(s.c.sendJson({{"type", "codec"}, {"seq", 4}, {"codec", "vp8"}, {"bitrate_kbps", 800}}));
  auto u = s.c.readType("unchanged");
  ASSERT_TRUE(u);
  EXPECT_EQ((*u)["seq"], 4);
}

// SSS_FAULTS=drop:6: the sixth frame ready to be sent is skipped as if a newer frame had
// superseded it. Frames are numbered when sent, so the frame numbered 5 is the last one before
// the gap and the one numbered 6 the first after it. The first one or two frames of the session
// are JPEGs (before the codec message takes effect), so frames 5 and 6 are video; without the
// keyframe rule frame 6 would be a delta frame whose reference the client never got.
class VideoSkip : public Video {
 protected:
  static void SetUpTestSuite() {
    SssdProcess::Options o;
    o.env = {{"SSS_FAULTS", "drop:6"}};
    start({"--keyframe-interval", "1000"}, o);
  }
};

TEST_F(VideoSkip, NoDeltaFrameFollowsASkippedFrame) {
  VideoSession s(server_->port());
  ASSERT_TRUE(s.open());
  std::optional<Frame> f;
  int keyframes = 0;
  do {
    f = s.video();
    ASSERT_TRUE(f);
    keyframes += f->header.keyframe() ? 1 : 0;
    if (f->header.frame == 5) {
      EXPECT_EQ(keyframes, 1) << "frames 2..5: one keyframe, then deltas";
    }
  } while (f->header.frame < 6);
  ASSERT_EQ(f->header.frame, 6u);
  EXPECT_TRUE(f->header.keyframe()) << "frame 6 is a delta frame after a skipped frame";
  // And the stream goes on with delta frames (the interval is 1000), all decodable.
  int deltas = 0;
  for (int i = 0; i < 4; ++i) {
    f = s.video();
    ASSERT_TRUE(f);
    deltas += f->header.keyframe() ? 0 : 1;
  }
  EXPECT_GE(deltas, 3);
  const auto metrics = httpGet(server_->port(), "/metrics");
  EXPECT_GE(metricValue(metrics.response.body(), "sssd_frames_dropped_total"), 1.0);
}
