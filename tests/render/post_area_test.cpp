// Bloom and the composite shade only the rectangles around the frame's content and clear the
// rest to the background's colour (view_setup.h: postRects, composite_pass.h: background). The
// image must be byte for byte what the whole-frame passes give (RendererConfig::postFullFrame):
// a rectangle too small would cut a bloom halo or an SSS edge, a wrong clear colour would show
// in every background pixel. Across views, tone mappings, bloom reaches, sizes, SSS modes, a
// comparison, refinement and the interactive tier.
#include <memory>
#include <string>

#include "glb_writer.h"
#include "render_fixture.h"
#include "scene/model.h"
#include "scene/model_import.h"

namespace sss::test {
namespace {

class PostAreaTest : public RenderTest {
 public:
  static void SetUpTestSuite() {
    RenderTest::SetUpTestSuite();
    if (fullFrame_) return;
    RendererConfig config;
    config.validation = true;
    config.postFullFrame = true;
    fullFrame_ = Renderer::create(config);
  }
  // Destroyed here, before the process exits: a second renderer destroyed among the static
  // destructors (after the validation layer's own globals) crashed the exit.
  static void TearDownTestSuite() {
    fullFrame_.reset();
    RenderTest::TearDownTestSuite();
  }
  void TearDown() override {
    RenderTest::TearDown();
    EXPECT_EQ(fullFrame_->validationMessageCount(), 0u) << "Vulkan validation reported messages";
  }

  struct Pair {
    Frame restricted, whole;
    Image a, b;
  };
  // The same still (or interactive frame) from both renderers.
  static Pair renderBoth(const std::string& patch, uint32_t w, uint32_t h, uint32_t samples = 1,
                         bool interactive = false, std::shared_ptr<const ModelData> model = nullptr) {
    const RenderParams p = paramsFrom(patch);
    FrameOptions o;
    o.samples = samples;
    o.interactive = interactive;
    o.model = std::move(model);
    auto ta = renderer().createTarget(w, h);
    auto tb = fullFrame_->createTarget(w, h);
    Pair out;
    out.restricted = renderer().render(*ta, p, o);
    out.a = imageOf(out.restricted);
    out.whole = fullFrame_->render(*tb, p, o);
    out.b = imageOf(out.whole);
    return out;
  }

  static std::unique_ptr<Renderer> fullFrame_;
};

std::unique_ptr<Renderer> PostAreaTest::fullFrame_;

// Where the pair differs, for the failure message.
std::string firstPostDifference(const Image& a, const Image& b) {
  for (uint32_t y = 0; y < a.height; ++y)
    for (uint32_t x = 0; x < a.width; ++x)
      for (int c = 0; c < 4; ++c)
        if (a.px(x, y)[c] != b.px(x, y)[c])
          return "first at (" + std::to_string(x) + ", " + std::to_string(y) + ") channel " + std::to_string(c) + ": " +
                 std::to_string(a.px(x, y)[c]) + " vs " + std::to_string(b.px(x, y)[c]);
  return "none";
}

struct PostAreaCase {
  const char* name;
  const char* patch;
  uint32_t width, height, samples;
  bool interactive;
};

const PostAreaCase kPostAreaCases[] = {
    {"default", "{}", 320, 180, 1, false},
    {"default_720p", "{}", 1280, 720, 1, false},
    {"odd_size", "{}", 250, 141, 1, false},
    {"view_diffuse", R"({"debug":{"view":"diffuse"}})", 320, 180, 1, false},
    {"view_specular", R"({"debug":{"view":"specular"}})", 320, 180, 1, false},
    {"view_depth", R"({"debug":{"view":"depth"}})", 320, 180, 1, false},
    {"view_matte", R"({"debug":{"view":"matte"}})", 320, 180, 1, false},
    {"view_bloom", R"({"debug":{"view":"bloom"},"bloom":{"threshold":0.2,"intensity":2}})", 320, 180, 1, false},
    {"filmic_exposed", R"({"post":{"tonemap":"filmic","exposure":2.7}})", 320, 180, 1, false},
    {"dark_exposure", R"({"post":{"exposure":0.3,"aa":"none"}})", 320, 180, 1, false},
    // A wide, strong halo from a head that fills the frame's height (bloom reaching the edges).
    {"wide_bloom_close", R"({"camera":{"distance":0.3},"bloom":{"threshold":0.15,"intensity":1.5,"radius":32}})", 320, 180,
     1, false},
    // The same halo around a head far away: most of its reach lies outside the content.
    {"wide_bloom_far", R"({"camera":{"distance":1.2},"bloom":{"threshold":0.1,"intensity":3,"radius":32}})", 320, 180, 1,
     false},
    // A threshold under the background's luminance: every pixel blooms, nothing is restricted.
    {"threshold_under_background", R"({"bloom":{"threshold":0.001,"intensity":1}})", 320, 180, 1, false},
    {"bloom_off", R"({"bloom":{"enabled":false}})", 320, 180, 1, false},
    {"six_gaussian", R"({"sss":{"mode":"six_gaussian"}})", 320, 180, 1, false},
    {"reference_sss", R"({"sss":{"quality":"reference"}})", 160, 90, 1, false},
    {"objects", R"({"scene":{"sphere":true,"teapot":true}})", 320, 180, 1, false},
    {"off_to_the_side", R"({"camera":{"yaw":70,"target":[0.12,0,0]}})", 320, 180, 1, false},
    {"comparison", R"({"compare":{"enabled":true,"split":0.4,"b":{"sss":{"enabled":false},"bloom":{"radius":20}}}})", 320,
     180, 1, false},
    {"refined_still", "{}", 160, 90, 4, false},
    {"interactive", "{}", 448, 252, 1, true},
};

class PostAreaCases : public PostAreaTest, public ::testing::WithParamInterface<PostAreaCase> {};

TEST_P(PostAreaCases, TheSameBytesAsTheWholeFramePasses) {
  const PostAreaCase& c = GetParam();
  const Pair p = renderBoth(c.patch, c.width, c.height, c.samples, c.interactive);
  EXPECT_TRUE(p.a == p.b) << c.name << ": " << firstPostDifference(p.a, p.b);
  // (a comparison's sides each shade their columns and what FXAA reads beside them)
  EXPECT_GE(p.whole.compositePixels, uint64_t(c.width) * c.height) << "the whole-frame renderer shades every pixel";
}

INSTANTIATE_TEST_SUITE_P(Post, PostAreaCases, ::testing::ValuesIn(kPostAreaCases),
                         [](const auto& info) { return std::string(info.param.name); });

// An uploaded model (tests/support's scene: a skin sphere, a cube, an alpha-masked card): its
// primitives' boxes bound the content.
TEST_F(PostAreaTest, AnUploadedModelGivesTheSameBytes) {
  auto model = std::make_shared<const ModelData>(importModel(testScene().glb(), "test scene", ImportLimits{}));
  const char* patches[] = {R"({"camera":{"distance":0.7}})",
                           R"({"camera":{"distance":1.5},"bloom":{"threshold":0.1,"intensity":3,"radius":24}})"};
  for (const char* patch : patches) {
    const Pair p = renderBoth(patch, 256, 144, 1, false, model);
    EXPECT_TRUE(p.a == p.b) << patch << ": " << firstPostDifference(p.a, p.b);
    EXPECT_LT(p.restricted.compositePixels, uint64_t(256) * 144) << patch;
  }
}

// The restriction is real: the default view's composite shades well under the whole frame
// (the head and its halo are about half of a 16:9 frame), while a scene whose objects have no
// CPU copy to bound them, and a background that blooms, shade all of it.
TEST_F(PostAreaTest, TheCompositeShadesOnlyAroundTheContent) {
  const uint32_t w = 320, h = 180;
  const Pair def = renderBoth("{}", w, h);
  EXPECT_LT(def.restricted.compositePixels, uint64_t(w) * h * 7 / 10);
  EXPECT_GT(def.restricted.compositePixels, uint64_t(w) * h * 3 / 10);
  const Pair objects = renderBoth(R"({"scene":{"sphere":true}})", w, h);
  EXPECT_EQ(objects.restricted.compositePixels, uint64_t(w) * h);
  const Pair blooming = renderBoth(R"({"bloom":{"threshold":0.001}})", w, h);
  EXPECT_EQ(blooming.restricted.compositePixels, uint64_t(w) * h);
  // A head entirely off screen: nothing to shade, the frame is the background.
  const Pair away = renderBoth(R"({"camera":{"target":[2,0,0]}})", w, h);
  EXPECT_EQ(away.restricted.compositePixels, 0u);
  EXPECT_TRUE(away.a == away.b) << firstPostDifference(away.a, away.b);
}

}  // namespace
}  // namespace sss::test
