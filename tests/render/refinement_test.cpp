// Progressive refinement of stills (FrameOptions::samples): samples of one state with new
// sub-pixel jitter, averaged in linear light after tone mapping. What a client relies on:
// deterministic images per (parameters, samples), one sample at a time equal to all at once, a
// changed state starting afresh, and edges that converge (an anti-aliased outline).
#include <cmath>

#include "render_fixture.h"

namespace sss::test {
namespace {

constexpr uint32_t kRefineW = 160, kRefineH = 90;

Image renderSamples(const std::string& patch, uint32_t samples) {
  auto target = RenderTest::renderer().createTarget(kRefineW, kRefineH);
  FrameOptions o;
  o.samples = samples;
  Frame f = RenderTest::renderer().render(*target, RenderTest::paramsFrom(patch), o);
  EXPECT_EQ(f.samples, samples);
  return imageOf(f);
}

// Pixels whose luminance differs by more than `threshold` levels.
size_t differingPixels(const Image& a, const Image& b, int threshold) {
  size_t n = 0;
  for (size_t i = 0; i < size_t(a.width) * a.height; ++i)
    n += std::abs(lum(&a.rgba[i * 4]) - lum(&b.rgba[i * 4])) > threshold;
  return n;
}

// Background pixels next to geometry that are not the plain background colour: an
// anti-aliased outline blends into them, an aliased one does not.
size_t intermediateEdgePixels(const Image& img, const Classes& cls) {
  size_t n = 0;
  const int background = lum(img.px(0, 0));
  for (uint32_t y = 1; y + 1 < kRefineH; ++y)
    for (uint32_t x = 1; x + 1 < kRefineW; ++x) {
      size_t i = size_t(y) * kRefineW + x;
      bool edge = (cls.depth[i] == 0) != (cls.depth[i + 1] == 0) || (cls.depth[i] == 0) != (cls.depth[i + kRefineW] == 0);
      if (!edge || cls.depth[i] != 0) continue;  // background pixels next to geometry
      n += std::abs(lum(img.px(x, y)) - background) > 4;
    }
  return n;
}

TEST_F(RenderTest, RefinedStillsAreDeterministic) {
  Image a = renderSamples("{}", 4);
  Image b = renderSamples("{}", 4);
  EXPECT_TRUE(a == b) << "two 4-sample renders of one state differ";
}

TEST_F(RenderTest, OneSampleAtATimeEqualsAllAtOnce) {
  auto target = renderer().createTarget(kRefineW, kRefineH);
  const RenderParams p = paramsFrom("{}");
  Frame f;
  for (uint32_t n = 1; n <= 4; ++n) {
    FrameOptions o;
    o.samples = n;
    o.readback = n == 2 || n == 4;  // the server reads back only the frames it sends
    f = renderer().render(*target, p, o);
    EXPECT_EQ(f.rgba == nullptr, !o.readback) << "sample " << n;
  }
  Image stepwise = imageOf(f);
  EXPECT_TRUE(stepwise == renderSamples("{}", 4)) << "samples added one by one differ from four at once";
}

// A refinement sample that gives way part-way (FrameOptions::interrupted) leaves the target as
// it was: the sample rendered again later gives the image an uninterrupted run gives, at each
// of the points where it may stop.
TEST_F(RenderTest, ASampleThatGivesWayLeavesTheTargetAsItWas) {
  const RenderParams p = paramsFrom("{}");
  const Image expected = renderSamples("{}", 3);
  for (int stopAt = 1; stopAt <= 2; ++stopAt) {
    auto target = renderer().createTarget(kRefineW, kRefineH);
    FrameOptions o;
    o.samples = 1;
    (void)renderer().render(*target, p, o);  // the still (one sample, kept in the target)
    for (uint32_t n = 2; n <= 3; ++n) {
      int asked = 0;
      FrameOptions giveWay;
      giveWay.samples = n;
      giveWay.interrupted = [&] { return ++asked == stopAt; };
      Frame stopped = renderer().render(*target, p, giveWay);
      EXPECT_TRUE(stopped.interrupted) << "sample " << n << ", stop at part " << stopAt;
      EXPECT_EQ(stopped.rgba, nullptr);
      EXPECT_EQ(asked, stopAt) << "asked between the parts until it stopped";
      int again = 0;
      FrameOptions resume;
      resume.samples = n;
      resume.interrupted = [&] { return ++again > 2; };  // asked twice, never stops
      Frame f = renderer().render(*target, p, resume);
      EXPECT_FALSE(f.interrupted);
      EXPECT_EQ(again, 2) << "a sample is asked twice: after the G-buffer and after SSS";
      if (n == 3) {
        EXPECT_TRUE(imageOf(f) == expected) << "stop at part " << stopAt << ": differs from 3 samples at once";
      }
    }
  }
}

TEST_F(RenderTest, AChangedStateRestartsTheAccumulation) {
  auto target = renderer().createTarget(kRefineW, kRefineH);
  FrameOptions o;
  o.samples = 4;
  (void)renderer().render(*target, paramsFrom("{}"), o);
  // A different camera: its 4 samples must not include the old state's.
  const std::string moved = R"({"camera":{"yaw":20}})";
  Frame f = renderer().render(*target, paramsFrom(moved), o);
  EXPECT_TRUE(imageOf(f) == renderSamples(moved, 4));
  // An interactive frame accumulates nothing: refining afterwards starts again from sample 1.
  FrameOptions interactive;
  interactive.interactive = true;
  (void)renderer().render(*target, paramsFrom(moved), interactive);
  FrameOptions two;
  two.samples = 2;
  f = renderer().render(*target, paramsFrom(moved), two);
  EXPECT_TRUE(imageOf(f) == renderSamples(moved, 2));
  // stream.* changes how frames are streamed, not what they show: the samples are kept.
  Frame more = renderer().render(*target, paramsFrom(R"({"camera":{"yaw":20},"stream":{"interactive_scale":0.5}})"), o);
  EXPECT_TRUE(imageOf(more) == renderSamples(moved, 4));
}

TEST_F(RenderTest, RefinementAntiAliasesTheOutline) {
  // SSS and bloom off so that only geometry edges differ between the frames; no single-frame
  // anti-aliasing, so that the 1-sample frame shows the aliased outline the jitter resolves.
  const std::string open = R"({"sss":{"enabled":false},"bloom":{"enabled":false},"post":{"aa":"none"})";
  const std::string patch = open + "}";
  Classes cls = classify(open, kRefineW, kRefineH);
  Image one = renderSamples(patch, 1);
  Image sixteen = renderSamples(patch, 16);
  const size_t before = intermediateEdgePixels(one, cls), after = intermediateEdgePixels(sixteen, cls);
  std::printf("background pixels on the outline with intermediate values: 1 sample %zu, 16 samples %zu\n", before,
              after);
  EXPECT_GT(after, before + before / 2 + 10) << "16 jittered samples should blend the outline into the background";
  // Away from edges the image stays: the refinement sharpens edges, it does not move the picture.
  EXPECT_LT(differingPixels(one, sixteen, 24), size_t(kRefineW) * kRefineH / 20);
}

}  // namespace
// The interactive tier (FrameOptions::interactive) filters shadows more cheaply: it changes
// pixels at shadow edges only, and a still on the same target after an interactive frame of the
// same state is the full-quality still, not the interactive G-buffer reused.
TEST_F(RenderTest, InteractiveTierChangesShadowEdgesOnlyAndIsNotReusedForTheStill) {
  const std::string sideLit = R"({"lights":[],"light":{"position":[0.6,0.1,0.1]},"bloom":{"enabled":false}})";
  const RenderParams p = paramsFrom(sideLit);
  Image still = renderSamples(sideLit, 1);
  auto target = renderer().createTarget(kRefineW, kRefineH);
  FrameOptions interactive;
  interactive.interactive = true;
  Image moving = imageOf(renderer().render(*target, p, interactive));
  Image after = imageOf(renderer().render(*target, p, FrameOptions{}));
  EXPECT_TRUE(after == still) << "the still after an interactive frame reused its cheaper G-buffer";
  const size_t changed = differingPixels(moving, still, 2);
  EXPECT_GT(changed, 0u) << "the interactive tier filters shadows as the still does";
  EXPECT_LT(changed, size_t(kRefineW) * kRefineH / 10) << "the interactive tier changed more than shadow edges";
  Image unshadowedStill = renderSamples(R"({"lights":[],"light":{"position":[0.6,0.1,0.1],"shadow":false}})", 1);
  auto t2 = renderer().createTarget(kRefineW, kRefineH);
  Image unshadowedMoving =
      imageOf(renderer().render(*t2, paramsFrom(R"({"lights":[],"light":{"position":[0.6,0.1,0.1],"shadow":false}})"), interactive));
  EXPECT_TRUE(unshadowedMoving == unshadowedStill) << "without shadows both tiers are one image";
}

}  // namespace sss::test
