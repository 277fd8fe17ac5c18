// Shared set-up of the rendering tests (see render_fixture.h).
#include "render_fixture.h"

namespace sss::test {

std::unique_ptr<Renderer> RenderTest::renderer_;

void RenderTest::SetUpTestSuite() {
  if (renderer_) return;
  RendererConfig config;
  config.validation = true;  // every rendering test runs under the validation layer
  renderer_ = Renderer::create(config);  // throws (and fails the suite) without assets or device
}

void RenderTest::TearDownTestSuite() {}

void RenderTest::SetUp() {
  ASSERT_NE(renderer_, nullptr) << "the renderer could not be created";
  messagesBefore_ = renderer_->validationMessageCount();
}

void RenderTest::TearDown() {
  if (renderer_) {
    EXPECT_EQ(renderer_->validationMessageCount(), messagesBefore_) << "Vulkan validation reported messages";
  }
}

RenderParams RenderTest::paramsFrom(const std::string& patch) {
  RenderParams params;
  nlohmann::json j;
  if (auto err = parseJson(patch, j)) ADD_FAILURE() << err->message;
  if (auto err = applyPatch(params, j)) ADD_FAILURE() << err->message;
  return params;
}

Image RenderTest::render(const std::string& patch, uint32_t width, uint32_t height, uint32_t samples) {
  auto target = renderer_->createTarget(width, height);
  return imageOf(renderer_->render(*target, paramsFrom(patch), FrameOptions{.samples = samples}));
}

// The blur step is divided by linear depth: from closer, the blur covers more pixels. With the
// seed's blur (follow surface off) the band of skin darkened by the background next to the
// silhouette is a direct measure of the blur's reach in pixels. Measured on 16-sample stills: a
// single sample rounds each tap to a whole pixel, which at this size puts the innermost taps on
// the centre; the samples' tap jitter makes their mean the kernel's true (sub-pixel) footprint.
double silhouetteBandWidth(double distance, bool followSurface) {
  constexpr uint32_t kSamples = 16;
  const uint32_t w = 256, h = 144;
  // The key light alone, unshadowed: the rim light or a shadow would hide the band.
  std::string base = R"({"lights":[],"light":{"shadow":false},"bloom":{"enabled":false},"debug":{"view":"diffuse"},"camera":{"distance":)" +
                     std::to_string(distance) + "}";
  std::string follow = followSurface ? "true" : "false";
  Image off = RenderTest::render(base + R"(,"sss":{"enabled":false}})", w, h, kSamples);
  Image on = RenderTest::render(base + R"(,"sss":{"mode":"separable","transmittance":false,"follow_surface":)" + follow + "}}", w, h, kSamples);
  Classes cls = classify(base, w, h);
  size_t boundary = 0, darkened = 0;
  for (uint32_t y = 1; y + 1 < h; ++y)
    for (uint32_t x = 1; x + 1 < w; ++x) {
      size_t i = size_t(y) * w + x;
      if (cls.matte[i] < 128) continue;
      bool edge = cls.depth[i - 1] == 0 || cls.depth[i + 1] == 0 || cls.depth[i - w] == 0 || cls.depth[i + w] == 0;
      boundary += edge;
      int before = lum(&off.rgba[i * 4]), after = lum(&on.rgba[i * 4]);
      if (after + 4 < before && before > 30) ++darkened;
    }
  EXPECT_GT(boundary, 50u);
  return double(darkened) / double(std::max<size_t>(boundary, 1));
}

}  // namespace sss::test
