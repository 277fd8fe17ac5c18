// sssPixelRect: where the SSS passes run. A rectangle too small would leave skin unblurred (the
// golden-image tests would show it); one too large only costs time. These pin the geometry.
#include <algorithm>

#include <gtest/gtest.h>

#include "params.h"
#include "view_setup.h"

namespace sss {
namespace {

// A square of side `s` (metres) facing the default camera, centred at (cx, cy, z).
struct Quad {
  std::vector<glm::vec3> positions;
  std::vector<uint32_t> triangles{0, 1, 2, 0, 2, 3};
  Quad(float cx, float cy, float z, float s) {
    float h = s / 2;
    positions = {{cx - h, cy - h, z}, {cx + h, cy - h, z}, {cx + h, cy + h, z}, {cx - h, cy + h, z}};
  }
};

TEST(SssPixelRect, CoversTheProjectedSkinPlusThePassReach) {
  RenderParams p;  // camera 0.55 m in front of the origin, looking at it
  Quad q(0.0f, 0.0f, 0.0f, 0.1f);
  PixelRect none = sssPixelRect(p, 1280, 720, q.positions, q.triangles, 0.0f);
  PixelRect wide = sssPixelRect(p, 1280, 720, q.positions, q.triangles, 2.0f);
  // 0.1 m at 0.55 m with a 30 degree field of view: 0.1 / (2 * 0.55 * tan 15deg) * 720 = 244 px.
  EXPECT_NEAR(double(none.height), 244.0 + 4.0, 3.0);  // + 2 px on each side for bilinear taps
  EXPECT_NEAR(double(none.width), double(none.height), 1.0);
  EXPECT_TRUE(none.contains(640, 360));
  EXPECT_FALSE(none.contains(100, 100));
  // Growing by the reach: 2 profile mm = 2 * 15 mm / 3 = 10 mm on the skin, ~24 px here.
  EXPECT_NEAR(double(wide.height - none.height), 2 * 24.4, 3.0);
  EXPECT_NEAR(double(wide.width - none.width), 2 * 24.4, 3.0);
  // A wider SSS (sss.width) reaches further.
  p.sss.width = 0.03;
  PixelRect wider = sssPixelRect(p, 1280, 720, q.positions, q.triangles, 2.0f);
  EXPECT_GT(wider.height, wide.height + 40);
}

TEST(SssPixelRect, EmptyWhenTheSkinIsOffScreenAndFullWhenItReachesTheCamera) {
  RenderParams p;
  Quad away(3.0f, 0.0f, 0.0f, 0.1f);  // far to the side
  EXPECT_TRUE(sssPixelRect(p, 640, 360, away.positions, away.triangles, 2.0f).empty());
  Quad atCamera(0.0f, 0.0f, 0.55f, 0.3f);  // through the camera's position
  PixelRect full = sssPixelRect(p, 640, 360, atCamera.positions, atCamera.triangles, 2.0f);
  EXPECT_EQ(full.x, 0);
  EXPECT_EQ(full.y, 0);
  EXPECT_EQ(full.width, 640u);
  EXPECT_EQ(full.height, 360u);
}

TEST(SssPixelRect, ATriangleCrossingTheScreenEdgeCountsOnlyWithItsVisiblePart) {
  RenderParams p;
  // A long thin triangle from the screen's centre to far below and right of it: its bounding
  // box reaches x = 1280, but its visible part ends far left of that.
  std::vector<glm::vec3> pos = {{0.0f, 0.0f, 0.0f}, {0.01f, 0.0f, 0.0f}, {0.6f, -2.0f, 0.0f}};
  std::vector<uint32_t> tri = {0, 1, 2};
  PixelRect r = sssPixelRect(p, 1280, 720, pos, tri, 0.0f);
  ASSERT_FALSE(r.empty());
  EXPECT_EQ(r.y + int32_t(r.height), 720);  // reaches the bottom
  EXPECT_LT(r.x + int32_t(r.width), 900);   // but not the right edge
}

// The sphere and the teapot beside an uploaded model follow its width; at the head's width
// they are where the head's own matrices put them.
TEST(SceneObjects, SphereAndTeapotFollowTheModelsWidth) {
  const glm::mat4 sphereAtHead = sphereModelMatrix(kHeadHalfWidth), teapotAtHead = teapotModelMatrix(kHeadHalfWidth);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) {
      EXPECT_NEAR(sphereAtHead[c][r], sphereModelMatrix()[c][r], 1e-6f);
      EXPECT_NEAR(teapotAtHead[c][r], teapotModelMatrix()[c][r], 1e-6f);
    }
  const float wide = 0.4f;
  EXPECT_NEAR(sphereModelMatrix(wide)[3][0], -(wide + 0.065f), 1e-6f);
  EXPECT_NEAR(teapotModelMatrix(wide)[3][0], wide + 0.075f, 1e-6f);
  EXPECT_EQ(sphereModelMatrix(wide)[3][1], sphereModelMatrix()[3][1]);
}

// postRects: where bloom and the composite shade. The bloom rectangle must hold every texel a
// 3-sigma blur of the content's bright texels reaches, and the composite every pixel that reads
// such a texel; both stay on the screen.
TEST(PostRects, CoverTheBloomsReachAroundTheContentAndStayOnScreen) {
  const PixelRect content{400, 100, 480, 500};
  const float sigma = 8.0f;  // full-resolution pixels
  const PostRects r = postRects(content, 1280, 720, 320, 180, true, sigma);
  // 3 sigma at the bloom's resolution is 6 texels: the content's texels 100..220 grown by that.
  EXPECT_LE(r.bloom.x, 100 - 6);
  EXPECT_GE(r.bloom.x + int32_t(r.bloom.width), 220 + 6);
  EXPECT_LE(r.bloom.y, 25 - 6);
  EXPECT_GE(r.bloom.y + int32_t(r.bloom.height), 150 + 6);
  // The bright pass covers the content's texels (100..220 x 25..150) with a margin, inside the
  // blur's rectangle.
  EXPECT_LE(r.bright.x, 100);
  EXPECT_GE(r.bright.x + int32_t(r.bright.width), 220);
  EXPECT_LE(r.bright.y, 25);
  EXPECT_GE(r.bright.y + int32_t(r.bright.height), 150);
  EXPECT_GT(r.bright.x, r.bloom.x);
  EXPECT_LT(r.bright.x + r.bright.width, r.bloom.x + r.bloom.width);
  // ... but not much more (the point is to shade less than the frame).
  EXPECT_GT(r.bloom.x, 100 - 16);
  EXPECT_LT(r.bloom.x + int32_t(r.bloom.width), 220 + 16);
  // The composite holds the content and a texel's worth (4 pixels) around the bloom's rectangle.
  EXPECT_LE(r.composite.x, std::min(content.x, 4 * r.bloom.x - 4));
  EXPECT_GE(r.composite.x + int32_t(r.composite.width), 4 * (r.bloom.x + int32_t(r.bloom.width)) + 4);
  EXPECT_LE(r.composite.y, 4 * r.bloom.y - 4);
  EXPECT_LT(r.composite.width, 1280u);
  // Near the screen's edge both are clamped to it.
  const PostRects edge = postRects({0, 0, 100, 720}, 1280, 720, 320, 180, true, sigma);
  EXPECT_EQ(edge.bloom.x, 0);
  EXPECT_EQ(edge.bloom.y, 0);
  EXPECT_EQ(edge.bloom.height, 180u);
  EXPECT_EQ(edge.composite.x, 0);
  EXPECT_EQ(edge.composite.height, 720u);
  // A width that is not a multiple of 4 (the bloom target rounds up: 113 texels for 450 pixels).
  const PostRects odd = postRects({440, 10, 10, 10}, 450, 253, 113, 64, true, sigma);
  EXPECT_EQ(odd.bloom.x + int32_t(odd.bloom.width), 113);
  EXPECT_EQ(odd.composite.x + int32_t(odd.composite.width), 450);
  // Without bloom, the content alone; without content, nothing.
  const PostRects noBloom = postRects(content, 1280, 720, 320, 180, false, sigma);
  EXPECT_EQ(noBloom.composite.x, content.x);
  EXPECT_EQ(noBloom.composite.width, content.width);
  EXPECT_TRUE(postRects({}, 1280, 720, 320, 180, true, sigma).composite.empty());
}

TEST(PostRects, GrownAndUnitedRectangles) {
  EXPECT_TRUE(grownRect({}, 5, 100, 100).empty());
  const PixelRect g = grownRect({10, 90, 20, 5}, 15, 100, 100);
  EXPECT_EQ(g.x, 0);
  EXPECT_EQ(g.y, 75);
  EXPECT_EQ(g.width, 45u);
  EXPECT_EQ(g.height, 25u);
  const PixelRect u = unitedRect({10, 10, 5, 5}, {20, 0, 10, 3});
  EXPECT_EQ(u.x, 10);
  EXPECT_EQ(u.y, 0);
  EXPECT_EQ(u.width, 20u);
  EXPECT_EQ(u.height, 15u);
  EXPECT_EQ(unitedRect({}, {1, 2, 3, 4}).width, 3u);
}

}  // namespace
}  // namespace sss
