// Single-frame anti-aliasing (post.aa "fxaa", renderer/passes/fxaa_pass.*): it changes pixels
// only next to edges, brings the outline closer to a supersampled render, keeps the rest of the
// composite's image, applies to interactive frames and first stills, and never reaches refined
// stills (they accumulate the image before FXAA) or the debug views.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "frame_masks.h"
#include "image_difference.h"
#include "render_fixture.h"
#include "srgb_image.h"

namespace sss::test {
namespace {

constexpr uint32_t kW = 192, kH = 108;
const std::string kAaNone = R"({"post":{"aa":"none"}})";
const std::string kAaFxaa = R"({"post":{"aa":"fxaa"}})";

Image renderWith(const RenderParams& p, uint32_t samples, bool interactive = false) {
  auto target = RenderTest::renderer().createTarget(kW, kH);
  FrameOptions o;
  o.samples = samples;
  o.interactive = interactive;
  return imageOf(RenderTest::renderer().render(*target, p, o));
}

bench::RgbaImage asRgba(const Image& img) { return {img.width, img.height, img.rgba.data()}; }

bool samePixel(const Image& a, const Image& b, size_t i) { return std::equal(&a.rgba[i * 4], &a.rgba[i * 4 + 4], &b.rgba[i * 4]); }

// FXAA's luma (fxaa.frag reads it from composite.frag's ldr alpha) in 8-bit levels.
double fxaaLuma(const uint8_t* p) { return 0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2]; }

// Chebyshev distance from each pixel to the nearest geometry pixel (depth view > 0), capped.
std::vector<int> distanceToGeometry(const Classes& cls, uint32_t w, uint32_t h, int cap) {
  std::vector<int> dist(size_t(w) * h, cap);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      if (cls.depth[size_t(y) * w + x] == 0) continue;
      for (int dy = -cap; dy <= cap; ++dy)
        for (int dx = -cap; dx <= cap; ++dx) {
          int xx = int(x) + dx, yy = int(y) + dy;
          if (xx < 0 || yy < 0 || xx >= int(w) || yy >= int(h)) continue;
          int& d = dist[size_t(yy) * w + xx];
          d = std::min(d, std::max(std::abs(dx), std::abs(dy)));
        }
    }
  return dist;
}

TEST_F(RenderTest, FxaaChangesOnlyPixelsNextToEdges) {
  const Image none = render(kAaNone, kW, kH);
  const Image fxaa = render(kAaFxaa, kW, kH);
  const Classes cls = classify(R"({"post":{"aa":"none"})", kW, kH);
  const std::vector<int> dist = distanceToGeometry(cls, kW, kH, 8);
  size_t changed = 0, changedFarBackground = 0, changedFlat = 0, flat = 0;
  for (uint32_t y = 1; y + 1 < kH; ++y)
    for (uint32_t x = 1; x + 1 < kW; ++x) {
      const size_t i = size_t(y) * kW + x;
      const bool same = samePixel(none, fxaa, i);
      changed += !same;
      // Background more than 2 px from any geometry: no edge there (and outside the pass's
      // rectangle for most of the frame).
      if (dist[i] > 2 && !same) ++changedFarBackground;
      // A flat neighbourhood (4-neighbour luma range well under FXAA's absolute threshold,
      // 0.0833 of full scale = 21 levels) is FXAA's early exit: untouched.
      double lo = 255, hi = 0;
      for (auto [dx, dy] : {std::pair{0, 0}, {1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        double l = fxaaLuma(none.px(x + dx, y + dy));
        lo = std::min(lo, l), hi = std::max(hi, l);
      }
      if (hi - lo < 16.0) {
        ++flat;
        changedFlat += !same;
      }
    }
  EXPECT_GT(changed, 100u) << "FXAA changed almost nothing: is the pass running?";
  EXPECT_EQ(changedFarBackground, 0u) << "background away from the geometry changed";
  EXPECT_GT(flat, size_t(kW) * kH / 2) << "the frame should be mostly flat";
  EXPECT_EQ(changedFlat, 0u) << "pixels in flat neighbourhoods (no edge) changed";
}

// The issue's measure in small: the edge band (2 px each side of the outline) against the same
// view at 4x the size box-filtered in linear light, as sss-converge computes it.
// FXAA runs only where a mask of its own early-exit test says so (fxaa_edges.frag, so that
// llvmpipe skips the blocks without an edge): pixels whose contrast is just over FXAA's
// threshold must still be reached. Their share that FXAA changes, against the strong edges'.
TEST_F(RenderTest, FxaaReachesTheEdgesJustOverItsThreshold) {
  const Image none = render(kAaNone, kW, kH);
  const Image fxaa = render(kAaFxaa, kW, kH);
  size_t weak = 0, weakChanged = 0, strong = 0, strongChanged = 0;
  for (uint32_t y = 1; y + 1 < kH; ++y)
    for (uint32_t x = 1; x + 1 < kW; ++x) {
      double lo = 255, hi = 0;
      for (auto [dx, dy] : {std::pair{0, 0}, {1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        double l = fxaaLuma(none.px(x + dx, y + dy));
        lo = std::min(lo, l), hi = std::max(hi, l);
      }
      // fxaa.frag's early exit, in 8-bit levels: range < max(0.0833, 0.166 * max) of 255.
      const double threshold = std::max(0.0833 * 255.0, 0.166 * hi);
      const double contrast = (hi - lo) / threshold;
      const bool changed = !samePixel(none, fxaa, size_t(y) * kW + x);
      // (a margin over 1: the CPU's luma of the 8-bit colour is within a level of the shader's)
      if (contrast >= 1.15 && contrast < 2.0) ++weak, weakChanged += changed;
      if (contrast >= 2.0) ++strong, strongChanged += changed;
    }
  std::printf("FXAA changed %zu of %zu pixels at 1.15-2x its threshold, %zu of %zu above\n", weakChanged, weak,
              strongChanged, strong);
  ASSERT_GT(weak, 20u) << "the view has too few weak edges to test";
  // (149 of 408 here; a mask that missed them, e.g. at twice the threshold, changed 1)
  EXPECT_GT(double(weakChanged), 0.2 * double(weak)) << "FXAA skipped the edges just over its threshold";
  EXPECT_GT(double(strongChanged), 0.5 * double(strong));
}

TEST_F(RenderTest, FxaaBringsTheOutlineCloserToASupersampledRender) {
  const bench::RgbaImage reference = bench::boxDownsampleLinear(asRgba(render(kAaNone, kW * 4, kH * 4)), 4);
  const bench::FrameMasks masks =
      bench::computeMasks(asRgba(render(R"({"debug":{"view":"matte"}})", kW, kH)),
                          asRgba(render(R"({"debug":{"view":"depth"}})", kW, kH)));
  ASSERT_GT(masks.edgeBand.count(), 200u);
  const bench::RgbaImage none = asRgba(render(kAaNone, kW, kH)), fxaa = asRgba(render(kAaFxaa, kW, kH));
  auto psnr = [&](const bench::RgbaImage& frame, const bench::PixelMask& mask) {
    return bench::compareImages(frame, reference, mask).psnrDb;
  };
  std::printf("PSNR none / fxaa: edge band %.2f / %.2f dB, inner skin %.2f / %.2f dB, whole %.2f / %.2f dB\n",
              psnr(none, masks.edgeBand), psnr(fxaa, masks.edgeBand), psnr(none, masks.innerSkin),
              psnr(fxaa, masks.innerSkin), psnr(none, masks.whole), psnr(fxaa, masks.whole));
  EXPECT_GT(psnr(fxaa, masks.edgeBand), psnr(none, masks.edgeBand) + 2.0) << "FXAA should resolve the stair-stepped outline";
  // The frame as a whole gets closer too: what FXAA softens inside the skin (high-contrast
  // texture, which is sharper than the reference's at this small size) costs less than it gains.
  EXPECT_GT(psnr(fxaa, masks.whole), psnr(none, masks.whole) + 1.0);
}

// FXAA replaces only the pixels on edges: most of the frame keeps the composite's bytes (the
// "none" image), and what it writes is opaque like the rest.
TEST_F(RenderTest, FxaaKeepsTheRestOfTheImage) {
  const Image none = render(kAaNone, kW, kH);
  const Image fxaa = render(kAaFxaa, kW, kH);
  size_t same = 0;
  for (size_t i = 0; i < size_t(kW) * kH; ++i) same += samePixel(none, fxaa, i);
  EXPECT_GT(same, size_t(kW) * kH * 9 / 10);
  EXPECT_LT(same, size_t(kW) * kH);
  size_t opaque = 0;
  for (size_t i = 0; i < size_t(kW) * kH; ++i) opaque += fxaa.rgba[i * 4 + 3] == 255;
  EXPECT_EQ(opaque, size_t(kW) * kH) << "alpha must stay 255";
}

// Refinement is not anti-aliased by post.aa: the mean of N samples is the same whatever post.aa
// says, and a target whose first still was anti-aliased continues from the un-anti-aliased
// sample (as a fresh N-sample render does).
TEST_F(RenderTest, RefinementAccumulatesTheImageBeforeFxaa) {
  const Image refinedNone = renderWith(paramsFrom(kAaNone), 4);
  const Image refinedFxaa = renderWith(paramsFrom(kAaFxaa), 4);
  EXPECT_TRUE(refinedNone == refinedFxaa) << "post.aa changed a refined still";

  auto target = renderer().createTarget(kW, kH);
  FrameOptions first;  // the first still: one sample, anti-aliased
  Image still = imageOf(renderer().render(*target, paramsFrom(kAaFxaa), first));
  EXPECT_FALSE(still == render(kAaNone, kW, kH)) << "the first still should be anti-aliased";
  FrameOptions more;
  more.samples = 4;
  Frame refined = renderer().render(*target, paramsFrom(kAaFxaa), more);
  EXPECT_FALSE(refined.sceneReused) << "samples 2..4 must be rendered, not the first one kept";
  EXPECT_TRUE(imageOf(refined) == refinedFxaa) << "refinement started from the anti-aliased first still";

  // Switching post.aa keeps the accumulated samples: it is not part of what they show.
  auto other = renderer().createTarget(kW, kH);
  (void)renderer().render(*other, paramsFrom(kAaNone), more);
  FrameOptions resolveOnly;
  resolveOnly.samples = 4;
  Frame again = renderer().render(*other, paramsFrom(kAaFxaa), resolveOnly);
  EXPECT_TRUE(std::none_of(again.passes.begin(), again.passes.end(),
                           [](const PassTiming& p) { return p.name == "composite"; }))
      << "post.aa restarted the accumulation";
  EXPECT_TRUE(imageOf(again) == refinedNone);
}

TEST_F(RenderTest, InteractiveFramesAreAntiAliasedLikeTheFirstStill) {
  // Without shadow maps the interactive quality tier (cheaper shadow filtering) renders the
  // still's image, so the two must agree after FXAA too.
  auto unshadowed = [](RenderParams p) {
    p.light.shadow = false;
    p.lights.clear();
    return p;
  };
  const Image interactive = renderWith(unshadowed(paramsFrom(kAaFxaa)), 1, true);
  EXPECT_TRUE(interactive == renderWith(unshadowed(paramsFrom(kAaFxaa)), 1, false));
  EXPECT_FALSE(interactive == renderWith(unshadowed(paramsFrom(kAaNone)), 1, true));
}

TEST_F(RenderTest, DebugViewsAreNotAntiAliased) {
  for (const char* view : {"matte", "depth", "diffuse", "specular", "bloom"}) {
    const std::string v = std::string(R"("debug":{"view":")") + view + "\"}";
    EXPECT_TRUE(render("{" + v + R"(,"post":{"aa":"fxaa"}})", kW, kH) ==
                render("{" + v + R"(,"post":{"aa":"none"}})", kW, kH))
        << view;
  }
}

// The sphere and the teapot have no CPU copy of their meshes: with them the pass covers the
// whole frame, so their outlines (outside the head's rectangle) are anti-aliased too.
TEST_F(RenderTest, FxaaCoversTheSceneObjects) {
  const std::string scene = R"("scene":{"sphere":true,"teapot":true},"camera":{"yaw":35,"pitch":-20})";
  const Image none = render("{" + scene + R"(,"post":{"aa":"none"}})", kW, kH);
  const Image fxaa = render("{" + scene + R"(,"post":{"aa":"fxaa"}})", kW, kH);
  const Classes cls = classify("{" + scene, kW, kH);
  size_t objectEdgesChanged = 0;
  for (uint32_t y = 1; y + 1 < kH; ++y)
    for (uint32_t x = 1; x + 1 < kW; ++x) {
      const size_t i = size_t(y) * kW + x;
      // Non-skin geometry next to the background: the objects' outlines.
      const bool objectEdge = cls.depth[i] > 0 && cls.matte[i] < 128 &&
                              (cls.depth[i - 1] == 0 || cls.depth[i + 1] == 0 || cls.depth[i - kW] == 0 ||
                               cls.depth[i + kW] == 0);
      objectEdgesChanged += objectEdge && !samePixel(none, fxaa, i);
    }
  EXPECT_GT(objectEdgesChanged, 10u);
}

}  // namespace
}  // namespace sss::test
