// sssPixelRect: where the SSS passes run. A rectangle too small would leave skin unblurred (the
// golden-image tests would show it); one too large only costs time. These pin the geometry.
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

}  // namespace
}  // namespace sss
