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
  if (renderer_)
    EXPECT_EQ(renderer_->validationMessageCount(), messagesBefore_) << "Vulkan validation reported messages";
}

RenderParams RenderTest::paramsFrom(const std::string& patch) {
  RenderParams params;
  nlohmann::json j;
  if (auto err = parseJson(patch, j)) ADD_FAILURE() << err->message;
  if (auto err = applyPatch(params, j)) ADD_FAILURE() << err->message;
  return params;
}

Image RenderTest::render(const std::string& patch, uint32_t width, uint32_t height) {
  auto target = renderer_->createTarget(width, height);
  Frame frame = renderer_->render(*target, paramsFrom(patch));
  Image img{frame.width, frame.height, std::vector<uint8_t>(frame.rgba, frame.rgba + frame.sizeBytes())};
  return img;
}

}  // namespace sss::test
