// Rendering tests of the deferred skin pipeline on the Vulkan device (lavapipe in CI), with the
// validation layer on: each asserts a property of the image that breaks if the feature does.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <set>
#include <string>

#include "passes/gbuffer_pass.h"
#include "render_fixture.h"

namespace sss::test {
namespace {

using Pipeline = RenderTest;

// The G-buffer's pipelines are cached by GBufferVariant::key: two variants with one key would
// draw with the other's shader.
TEST(GBufferVariantTest, EveryVariantHasItsOwnKey) {
  std::set<uint32_t> keys;
  size_t variants = 0;
  GBufferVariant v;
  for (v.skinBrdf = 0; v.skinBrdf < 3; ++v.skinBrdf)
    for (int lights = 0; lights < 27; ++lights) {
      v.lights = {lights % 3, lights / 3 % 3, lights / 9};
      for (int flags = 0; flags < 8; ++flags) {
        v.transmit = flags & 1;
        v.interactive = flags & 2;
        v.sideB = flags & 4;
        for (v.material = 0; v.material < 128; ++v.material, ++variants) keys.insert(v.key());
      }
    }
  EXPECT_EQ(keys.size(), variants);
}

// The variant follows what the uniforms and constants hold, as the shader's branches did.
TEST(GBufferVariantTest, FollowsTheUniformsAndConstants) {
  gpu::FrameUniforms frame{};
  frame.skin.y = 2.0f;                                  // Kelemen
  frame.lights[0].position.w = 1.0f;                    // on, shadowed
  frame.lights[0].color.w = 1.0f;
  frame.lights[2].position.w = 1.0f;                    // on, no shadow; light 1 off
  frame.transmit = glm::vec4(0.0f, 1.0f, 1.0f, 1.0f);  // A without transmittance, B with
  gpu::ObjectConstants object{};
  object.material = glm::vec4(1.0f, 1.0f, 0.0f, 1.0f);  // skin with a normal map
  object.textures.z = 1.0f;                             // the file's tangents
  const GBufferVariant a = GBufferVariant::of(frame, object, false, false);
  EXPECT_EQ(a.skinBrdf, 2);
  EXPECT_EQ(a.lights, (std::array<int, gpu::kMaxLights>{2, 0, 1}));
  EXPECT_FALSE(a.transmit);
  EXPECT_EQ(a.material, 8u | 16u | 32u);
  const GBufferVariant b = GBufferVariant::of(frame, object, true, true);
  EXPECT_TRUE(b.transmit) << "side B's diffuse needs the transmittance path";
  EXPECT_TRUE(b.interactive);
  object.surface.y = 0.5f;  // a glTF material's own roughness
  EXPECT_EQ(GBufferVariant::of(frame, object, false, false).material, 1u | 8u | 16u | 32u);
}

TEST_F(Pipeline, EveryModeAndDebugViewRendersWithoutValidationMessages) {
  const char* modes[] = {R"("sss":{"enabled":false})", R"("sss":{"mode":"separable"})",
                         R"("sss":{"mode":"six_gaussian"})"};
  const char* views[] = {"final", "diffuse", "specular", "depth", "matte", "bloom"};
  for (const char* mode : modes)
    for (const char* view : views) {
      Image img = render(std::string("{") + mode + R"(,"debug":{"view":")" + view + R"("},"scene":{"sphere":true,"teapot":true}})",
                         64, 36);
      EXPECT_EQ(img.rgba.size(), 64u * 36u * 4u);
    }
}

TEST_F(Pipeline, DefaultFrameShowsALitHeadOnADarkBackground) {
  Image img = render("{}", 256, 144);
  const uint8_t* corner = img.px(2, 2);
  const uint8_t* centre = img.px(128, 60);  // forehead
  EXPECT_LT(lum(corner), 50);
  EXPECT_GT(lum(centre), 100);
  EXPECT_GT(centre[0], centre[2]) << "skin is warmer (redder) than it is blue";
  for (size_t i = 3; i < img.rgba.size(); i += 4) ASSERT_EQ(img.rgba[i], 255);
}

TEST_F(Pipeline, IdenticalParametersGiveIdenticalBytes) {
  const std::string patch = R"({"sss":{"mode":"six_gaussian"},"scene":{"sphere":true},"light":{"animate":true},"time":2.5})";
  Image a = render(patch);
  Image b = render(patch);
  EXPECT_TRUE(a == b);
  auto target = renderer().createTarget(192, 108);
  RenderParams params = paramsFrom(patch);
  Frame f1 = renderer().render(*target, params);
  std::vector<uint8_t> first(f1.rgba, f1.rgba + f1.sizeBytes());
  Frame f2 = renderer().render(*target, params);
  EXPECT_TRUE(std::equal(first.begin(), first.end(), f2.rgba));
  EXPECT_TRUE(first == a.rgba) << "a reused target renders the same bytes as a fresh one";
}

// SSS touches matte = 1 pixels only (bloom off: bloom spreads any change across the frame).
void expectSssOnlyOnSkin(const std::string& mode, bool objects) {
  const uint32_t w = 192, h = 108;
  std::string scene = objects ? R"(,"scene":{"sphere":true,"teapot":true})" : "";
  // No anti-aliasing either: FXAA blends the skin's changed outline into its neighbours.
  std::string base = R"({"bloom":{"enabled":false},"post":{"aa":"none"})" + scene;
  Image off = RenderTest::render(base + R"(,"sss":{"enabled":false}})", w, h);
  Image on = RenderTest::render(base + R"(,"sss":{"enabled":true,"mode":")" + mode + "\"}}", w, h);
  Classes cls = classify(base, w, h);
  size_t skinChanged = 0, nonSkinGeometry = 0;
  for (size_t i = 0; i < size_t(w) * h; ++i) {
    bool same = std::equal(&off.rgba[i * 4], &off.rgba[i * 4 + 4], &on.rgba[i * 4]);
    if (cls.matte[i] < 128) {
      ASSERT_TRUE(same) << "SSS changed non-skin pixel " << i % w << "," << i / w;
      if (cls.depth[i] > 0) ++nonSkinGeometry;
    } else if (!same) {
      ++skinChanged;
    }
  }
  EXPECT_GT(skinChanged, 500u) << "SSS must visibly change the skin";
  if (objects) {
    EXPECT_GT(nonSkinGeometry, 300u) << "the sphere and teapot must be in view";
  }
}

TEST_F(Pipeline, SeparableSssChangesOnlySkinPixels) { expectSssOnlyOnSkin("separable", false); }
TEST_F(Pipeline, SixGaussianSssChangesOnlySkinPixels) { expectSssOnlyOnSkin("six_gaussian", false); }
TEST_F(Pipeline, SphereAndTeapotShowNoSss) {
  expectSssOnlyOnSkin("separable", true);
  expectSssOnlyOnSkin("six_gaussian", true);
}

// d'Eon's profile puts red's weight in wide Gaussians and blue's in narrow ones: across the
// terminator of a side light, red bleeds into the shadow much more than blue.
TEST_F(Pipeline, SixGaussianSpreadsRedFurtherThanBlue) {
  const uint32_t w = 256, h = 144;
  // One light, no transmittance: the shadowed half is lit only by what scatters into it.
  std::string base = R"({"bloom":{"enabled":false},"debug":{"view":"diffuse"},"light":{"position":[0.6,0.0,0.05]},)"
                     R"("lights":[],"sss":{"transmittance":false})";
  Image off = render(base + R"(,"sss":{"enabled":false,"transmittance":false}})", w, h);
  Image on = render(base + R"(,"sss":{"mode":"six_gaussian","transmittance":false}})", w, h);
  Classes cls = classify(base, w, h);
  // Shadow side pixels (dark without SSS): how much light each channel gains relative to the
  // lit side's level.
  std::array<double, 3> gain{0, 0, 0};
  size_t n = 0;
  for (size_t i = 0; i < size_t(w) * h; ++i) {
    if (cls.matte[i] < 128 || lum(&off.rgba[i * 4]) > 40) continue;
    for (int c = 0; c < 3; ++c) gain[c] += std::max(0, int(on.rgba[i * 4 + c]) - int(off.rgba[i * 4 + c]));
    ++n;
  }
  ASSERT_GT(n, 200u) << "expected a shadowed half of the face";
  EXPECT_GT(gain[0], 2.0 * gain[2]) << "red gain " << gain[0] / n << " vs blue " << gain[2] / n;
  EXPECT_GT(gain[0], gain[1]);
}


TEST_F(Pipeline, CloserCameraWidensTheBlur) {
  double far = silhouetteBandWidth(0.8, false);
  double near = silhouetteBandWidth(0.4, false);
  EXPECT_GT(near, 0.5) << "the seed's blur darkens skin next to the background";
  EXPECT_GT(near, far * 1.4) << "band width near " << near << " px, far " << far << " px";
}

TEST_F(Pipeline, DepthViewGrowsWithDistance) {
  Image near = render(R"({"debug":{"view":"depth"},"camera":{"distance":0.45}})");
  Image far = render(R"({"debug":{"view":"depth"},"camera":{"distance":0.9}})");
  const uint8_t* a = near.px(96, 54);
  const uint8_t* b = far.px(96, 54);
  EXPECT_GT(a[0], 0) << "the head is at the centre";
  EXPECT_GT(b[0], a[0] + 20);
  EXPECT_EQ(near.px(1, 1)[0], 0) << "background has no depth";
}

TEST_F(Pipeline, EachDebugViewShowsItsOwnChannel) {
  const char* views[] = {"final", "diffuse", "specular", "depth", "matte", "bloom"};
  std::vector<Image> images;
  for (const char* view : views)
    images.push_back(render(std::string(R"({"bloom":{"threshold":0.3},"debug":{"view":")") + view + "\"}}"));
  for (size_t i = 0; i < images.size(); ++i)
    for (size_t j = i + 1; j < images.size(); ++j)
      EXPECT_FALSE(images[i] == images[j]) << views[i] << " and " << views[j] << " look the same";
  // Matte is binary: skin white, everything else black.
  for (size_t i = 0; i < images[4].rgba.size(); i += 4) {
    uint8_t v = images[4].rgba[i];
    ASSERT_TRUE(v == 0 || v == 255) << "matte value " << int(v);
  }
  // Specular is dark except highlights; diffuse carries most of the light.
  auto mean = [](const Image& img) {
    double s = 0;
    for (size_t i = 0; i < img.rgba.size(); i += 4) s += lum(&img.rgba[i]);
    return s / (img.rgba.size() / 4);
  };
  EXPECT_LT(mean(images[2]), mean(images[1]));
}

TEST_F(Pipeline, SssWidthZeroEqualsSssOff) {
  Image off = render(R"({"sss":{"enabled":false}})");
  Image zero = render(R"({"sss":{"width":0}})");
  EXPECT_TRUE(off == zero);
}

TEST_F(Pipeline, LightAnimationIsDrivenByTime) {
  Image t0 = render(R"({"light":{"animate":true},"time":0})");
  Image t1 = render(R"({"light":{"animate":true},"time":2})");
  Image still = render(R"({"light":{"animate":false},"time":2})");
  EXPECT_FALSE(t0 == t1);
  EXPECT_TRUE(t0 == still) << "at time 0 the animated light is at its base position";
}

TEST_F(Pipeline, TargetSizeLimitsAreEnforced) {
  EXPECT_THROW(renderer().createTarget(8, 100), std::invalid_argument);
  EXPECT_THROW(renderer().createTarget(100, 5000), std::invalid_argument);
  auto t = renderer().createTarget(16, 16);
  EXPECT_EQ(t->width(), 16u);
}

TEST_F(Pipeline, FrameReportsPassTimings) {
  auto target = renderer().createTarget(64, 36);
  Frame f = renderer().render(*target, paramsFrom(R"({"sss":{"mode":"six_gaussian"}})"));
  std::vector<std::string> names;
  for (const auto& p : f.passes) names.push_back(p.name);
  EXPECT_EQ(names.front(), "shadow_0") << "the key light's shadow map comes first";
  EXPECT_NE(std::find(names.begin(), names.end(), "gbuffer"), names.end());
  EXPECT_EQ(names.back(), "readback");
  // Six Gaussians, horizontal and vertical each, plus the wide steps' downsample and upsample.
  EXPECT_EQ(std::count_if(names.begin(), names.end(), [](const std::string& n) { return n.rfind("sss_g", 0) == 0; }), 14);
  EXPECT_GT(f.gpuMs, 0.0);
  EXPECT_GT(target->deviceMemoryBytes(), 64u * 36u * 4u * 8u);
}

}  // namespace
}  // namespace sss::test
