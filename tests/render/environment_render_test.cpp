// Image-based lighting in the renderer (docs/environment.md, renderer/environment.h): the white
// furnace (a uniform environment lights a white Lambertian sphere to its radiance, and GGX at
// F0 = 1 at every roughness), rotation (a turn shifts the map's columns; 360 is 0 bit for bit),
// a map without a sun lights as it does with sun "auto" or "off", the sun's shadow falls away
// from it, SSS spreads the environment's light on skin only, and the model's occlusion darkens
// its creases and not its forehead. Validation on, as in every rendering test.
#include <algorithm>
#include <cmath>
#include <memory>

#include <gtest/gtest.h>
#include <stb_image.h>

#include "environment.h"
#include "glb_writer.h"
#include "render_fixture.h"
#include "scene/assets.h"
#include "scene/model_import.h"

using nlohmann::json;

namespace sss::test {
namespace {

constexpr uint32_t kEnvW = 192, kEnvH = 108;
// The environment alone: no rig lights, nothing after the composite that spreads pixels.
const char* kEnvAlone = R"("lights":[],"light":{"intensity":0},"bloom":{"enabled":false},"post":{"aa":"none"})";

std::shared_ptr<const Environment> uniformEnvironmentOf(float radiance) {
  return makeEnvironment(EnvironmentImage{64, 32, std::vector<float>(64 * 32 * 3, radiance)});
}

std::shared_ptr<const Environment> sharedEnvironment(const char* file) {
  static std::map<std::string, std::shared_ptr<const Environment>> cache;
  auto& env = cache[file];
  if (!env) {
    const auto path = resolveAssetDir(std::nullopt) / "hdri" / file;
    int w = 0, h = 0, n = 0;
    float* data = stbi_loadf(path.c_str(), &w, &h, &n, 3);
    if (!data) throw std::runtime_error("cannot read " + path.string() + ": run .ci/setup");
    env = makeEnvironment({uint32_t(w), uint32_t(h), std::vector<float>(data, data + size_t(w) * h * 3)});
    stbi_image_free(data);
  }
  return env;
}

Image renderUnderEnvironment(const std::string& patch, const std::shared_ptr<const Environment>& env,
                const std::shared_ptr<const ModelData>& model = nullptr, uint32_t w = kEnvW, uint32_t h = kEnvH) {
  auto target = RenderTest::renderer().createTarget(w, h);
  FrameOptions options;
  options.environment = env;
  options.model = model;
  return imageOf(RenderTest::renderer().render(*target, RenderTest::paramsFrom(patch), options));
}

// The linear radiance of an 8-bit pixel channel of a Reinhard-mapped frame (exposure 1).
double linearOfReinhard(uint8_t v) {
  const double s = v / 255.0;
  const double lin = s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4);
  return lin / (1.0 - lin);
}

// A sphere of radius 0.1 m with one material.
std::shared_ptr<const ModelData> envSphereModel(const json& material) {
  GltfBuilder b;
  const int mat = b.addMaterial(material);
  b.addRootNode({{"mesh", b.addMesh(json::array({b.primitive(uvSphere(96, 48, 0.1f), mat, true, false)}))}});
  return std::make_shared<const ModelData>(importModel(b.glb(), "sphere", ImportLimits{}));
}

// The pixels well inside the model's outline (the depth view's geometry, eroded by 3 pixels).
std::vector<size_t> innerPixelsOf(const std::shared_ptr<const ModelData>& model, uint32_t w = kEnvW, uint32_t h = kEnvH) {
  Image depth = renderUnderEnvironment(std::string("{") + kEnvAlone + R"(,"debug":{"view":"depth"}})", nullptr, model, w, h);
  auto geometry = [&](int x, int y) { return x >= 0 && y >= 0 && x < int(w) && y < int(h) && depth.px(x, y)[0] > 0; };
  std::vector<size_t> inner;
  for (int y = 0; y < int(h); ++y)
    for (int x = 0; x < int(w); ++x) {
      bool all = true;
      for (int dy = -3; dy <= 3 && all; ++dy)
        for (int dx = -3; dx <= 3 && all; ++dx) all = geometry(x + dx, y + dy);
      if (all) inner.push_back(size_t(y) * w + x);
    }
  return inner;
}

class EnvironmentRenderTest : public RenderTest {};

TEST_F(EnvironmentRenderTest, WhiteFurnaceLightsAWhiteLambertianSphereToTheEnvironmentsRadiance) {
  // A skin material with specular 0 and SSS off: Lambertian; the Fitzpatrick type II tint is 1.
  auto sphere = envSphereModel({{"pbrMetallicRoughness", {{"baseColorFactor", {1, 1, 1, 1}}, {"metallicFactor", 0}}},
                             {"extras", {{"skin", true}}}});
  const auto inner = innerPixelsOf(sphere);
  ASSERT_GT(inner.size(), 2000u);
  Image img = renderUnderEnvironment(std::string("{") + kEnvAlone + R"(,"sss":{"enabled":false},"skin":{"specular":0},)" +
                            R"("environment":{"id":"uniform","occlusion":false}})",
                        uniformEnvironmentOf(1.0f), sphere);
  double worst = 0.0;
  for (size_t i : inner)
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(linearOfReinhard(img.rgba[i * 4 + c]) - 1.0));
  std::printf("white furnace, Lambertian: every inner pixel within %.2f %% of 1\n", 100.0 * worst);
  EXPECT_LT(worst, 0.02);
}

// GGX at F0 = 1 (a white metal) reflects all of a uniform environment at every roughness: the
// split sum's directional albedo with the multiple-scattering compensation (single-scatter GGX
// alone would lose up to a third of it at roughness 1).
TEST_F(EnvironmentRenderTest, WhiteFurnaceOfGgxAtF0OneHoldsAtEveryRoughness) {
  for (double roughness : {0.05, 0.25, 0.5, 0.75, 1.0}) {
    SCOPED_TRACE(roughness);
    auto sphere = envSphereModel({{"pbrMetallicRoughness",
                                {{"baseColorFactor", {1, 1, 1, 1}}, {"metallicFactor", 1}, {"roughnessFactor", roughness}}},
                               {"extras", {{"skin", false}}}});
    const auto inner = innerPixelsOf(sphere);
    Image img = renderUnderEnvironment(std::string("{") + kEnvAlone + R"(,"environment":{"id":"uniform","occlusion":false}})",
                          uniformEnvironmentOf(1.0f), sphere);
    double worst = 0.0;
    for (size_t i : inner)
      for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(linearOfReinhard(img.rgba[i * 4 + c]) - 1.0));
    std::printf("white furnace, GGX F0 = 1, roughness %.2f: within %.2f %%\n", roughness, 100.0 * worst);
    EXPECT_LT(worst, 0.03);
  }
}

// The map turned by 90 degrees lights and shows the head as the map whose columns are shifted by
// a quarter of its width does unturned (u of a world direction grows by r / 360 under a turn r).
TEST_F(EnvironmentRenderTest, RotationShiftsTheMapsColumnsAndAFullTurnIsNone) {
  EnvironmentImage map;
  {
    auto env = sharedEnvironment("venice_sunset_1k.hdr");
    map = env->background;
  }
  EnvironmentImage shifted = map;
  const uint32_t quarter = map.width / 4;
  for (uint32_t y = 0; y < map.height; ++y)
    for (uint32_t x = 0; x < map.width; ++x)
      for (int c = 0; c < 3; ++c)
        shifted.rgb[(size_t(y) * map.width + x) * 3 + c] = map.rgb[(size_t(y) * map.width + (x + quarter) % map.width) * 3 + c];
  const std::string base = std::string("{") + kEnvAlone + R"(,"environment":{"id":"m","background":"environment","rotation":)";
  auto turned = makeEnvironment(map), moved = makeEnvironment(shifted);
  Image a = renderUnderEnvironment(base + "90}}", turned);
  Image b = renderUnderEnvironment(base + "0}}", moved);
  double sum = 0.0;
  size_t off = 0;
  for (size_t i = 0; i < a.rgba.size(); i += 4)
    for (int c = 0; c < 3; ++c) {
      const int d = std::abs(int(a.rgba[i + c]) - int(b.rgba[i + c]));
      sum += d;
      off += d > 12;
    }
  const double mean = sum / double(a.rgba.size() / 4 * 3);
  std::printf("rotation 90 against the map shifted a quarter: mean |diff| %.3f levels, %zu channels off by > 12\n", mean,
              off);
  EXPECT_LT(mean, 1.0);
  EXPECT_LT(double(off), 0.005 * double(a.rgba.size()));
  EXPECT_EQ(renderUnderEnvironment(base + "360}}", turned), renderUnderEnvironment(base + "0}}", turned)) << "360 is 0, bit for bit";
  EXPECT_EQ(renderUnderEnvironment(base + "-360}}", turned), renderUnderEnvironment(base + "0}}", turned));
  EXPECT_NE(renderUnderEnvironment(base + "45}}", turned), renderUnderEnvironment(base + "0}}", turned));
}

TEST_F(EnvironmentRenderTest, AMapWithoutASunLightsTheSameWithSunAutoOrOff) {
  auto city = sharedEnvironment("potsdamer_platz_1k.hdr");
  ASSERT_FALSE(city->sun);
  const std::string base = std::string("{") + kEnvAlone + R"(,"environment":{"id":"city","sun":)";
  EXPECT_EQ(renderUnderEnvironment(base + R"("auto"}})", city), renderUnderEnvironment(base + R"("off"}})", city));
  auto sunset = sharedEnvironment("venice_sunset_1k.hdr");
  ASSERT_TRUE(sunset->sun);
  EXPECT_NE(renderUnderEnvironment(base + R"("auto"}})", sunset), renderUnderEnvironment(base + R"("off"}})", sunset));
}

// The studio's main soft box (its sun, most of its power) turned to the viewer's right (+x):
// the nose's shadow falls on the left cheek, and turned to the left on the right cheek.
TEST_F(EnvironmentRenderTest, TheSunsShadowOfTheNoseFallsAwayFromTheSun) {
  auto studio = sharedEnvironment("studio_small_03_1k.hdr");
  ASSERT_TRUE(studio->sun);
  const glm::vec3 d = studio->sun->direction;
  // A turn r moves a map direction's azimuth atan2(z, x) to atan2(z, x) - r (counter-clockwise
  // seen from above): r = the azimuth brings the sun to +x.
  const double toRight = glm::degrees(std::atan2(d.z, d.x));
  auto cheeks = [&](double rotation) {
    Image img = renderUnderEnvironment(std::string("{") + kEnvAlone + R"(,"sss":{"enabled":false},"environment":{"id":"s","rotation":)" +
                              std::to_string(std::fmod(rotation, 360.0)) + "}}",
                          studio, nullptr, 256, 256);
    // Beside the nose, a little below the eyes (the default view at 256x256).
    double left = 0, right = 0;
    for (int y = 140; y < 150; ++y)
      for (int x = 0; x < 8; ++x) left += lum(img.px(116 - x, y)), right += lum(img.px(140 + x, y));
    return left / right;
  };
  const double sunRight = cheeks(toRight), sunLeft = cheeks(toRight + 180.0);
  std::printf("left / right cheek beside the nose: sun at the right %.3f, at the left %.3f\n", sunRight, sunLeft);
  EXPECT_LT(sunRight, 0.9 * sunLeft);
}

// Laplacian energy of the luminance over the pixels a mask selects.
double laplacianEnergy(const Image& img, const std::vector<uint8_t>& mask, uint8_t want) {
  double sum = 0;
  size_t n = 0;
  for (uint32_t y = 1; y + 1 < img.height; ++y)
    for (uint32_t x = 1; x + 1 < img.width; ++x) {
      const size_t i = size_t(y) * img.width + x;
      if ((mask[i] > 127) != (want > 127)) continue;
      const double l = 4.0 * lum(img.px(x, y)) - lum(img.px(x - 1, y)) - lum(img.px(x + 1, y)) - lum(img.px(x, y - 1)) -
                       lum(img.px(x, y + 1));
      sum += l * l;
      ++n;
    }
  return n ? sum / double(n) : 0.0;
}

// The diffuse channel (what SSS blurs), away from the outlines (where nothing is blurred across).
TEST_F(EnvironmentRenderTest, SssSpreadsTheEnvironmentsLightOnSkinOnly) {
  auto city = sharedEnvironment("potsdamer_platz_1k.hdr");
  const uint32_t w = 256, h = 144;
  const std::string open = std::string("{") + kEnvAlone + R"(,"scene":{"sphere":true},"camera":{"distance":0.7})";
  const Classes classes = classify(open, w, h);
  auto eroded = [&](auto inside) {
    std::vector<uint8_t> mask(size_t(w) * h, 0);
    for (int y = 3; y + 3 < int(h); ++y)
      for (int x = 3; x + 3 < int(w); ++x) {
        bool all = true;
        for (int dy = -3; dy <= 3 && all; ++dy)
          for (int dx = -3; dx <= 3 && all; ++dx) all = inside(size_t(y + dy) * w + size_t(x + dx));
        mask[size_t(y) * w + x] = all ? 255 : 0;
      }
    return mask;
  };
  const auto skin = eroded([&](size_t i) { return classes.matte[i] > 127; });
  const auto other = eroded([&](size_t i) { return classes.depth[i] > 0 && classes.matte[i] < 128; });
  const std::string lit = R"(,"environment":{"id":"c"},"debug":{"view":"diffuse"}})";
  Image on = renderUnderEnvironment(open + lit, city, nullptr, w, h);
  Image off = renderUnderEnvironment(open + R"(,"sss":{"enabled":false})" + lit, city, nullptr, w, h);
  const double skinOn = laplacianEnergy(on, skin, 255), skinOff = laplacianEnergy(off, skin, 255);
  const double otherOn = laplacianEnergy(on, other, 255), otherOff = laplacianEnergy(off, other, 255);
  std::printf("high-frequency energy of the diffuse light, SSS on / off: skin %.1f / %.1f, the sphere %.1f / %.1f\n",
              skinOn, skinOff, otherOn, otherOff);
  EXPECT_LT(skinOn, 0.8 * skinOff);
  EXPECT_NEAR(otherOn, otherOff, 0.02 * otherOff + 1e-6) << "the sphere is not skin";
}

TEST_F(EnvironmentRenderTest, OcclusionDarkensTheCreasesAndNotTheForehead) {
  auto city = sharedEnvironment("potsdamer_platz_1k.hdr");
  const std::string base = std::string("{") + kEnvAlone + R"(,"environment":{"id":"c","occlusion":)";
  Image on = renderUnderEnvironment(base + "true}}", city, nullptr, 256, 256);
  Image off = renderUnderEnvironment(base + "false}}", city, nullptr, 256, 256);
  auto ratio = [&](int x0, int y0, int x1, int y1) {
    double a = 0, b = 0;
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) a += lum(on.px(x, y)), b += lum(off.px(x, y));
    return a / b;
  };
  // The default view at 256x256: the forehead, an eye's inner corner, the groove under the nose.
  const double forehead = ratio(112, 70, 144, 84), eye = ratio(112, 118, 120, 126), underNose = ratio(124, 160, 132, 166);
  std::printf("occlusion on / off: forehead %.3f, eye corner %.3f, under the nose %.3f\n", forehead, eye, underNose);
  EXPECT_GT(forehead, 0.97);
  EXPECT_LT(eye, forehead - 0.05);
  EXPECT_LT(underNose, forehead - 0.05);
}

// The prefiltered light (split sum, irradiance cube) against the brute-force reference of the
// same map (RendererConfig::environmentReference: 4096 samples of each integral per pixel, no
// occlusion), on a glossy sphere and on the head, for the three shared maps: at least 35 dB
// over the pixels with geometry, after tone mapping. The sun goes out as a light in both. The
// weakest case is the head under the studio's soft boxes (36.5 dB; 34.6 before the prefiltered
// cube was read along the lobe's dominant direction instead of the mirror direction).
class EnvironmentReferenceTest : public RenderTest {
 public:
  static void SetUpTestSuite() {
    RenderTest::SetUpTestSuite();
    if (reference_) return;
    RendererConfig config;
    config.validation = true;
    config.environmentReference = true;
    reference_ = Renderer::create(config);
  }
  static void TearDownTestSuite() {
    reference_.reset();
    RenderTest::TearDownTestSuite();
  }
  void TearDown() override {
    EXPECT_EQ(reference_->validationMessageCount(), 0u) << "Vulkan validation reported messages";
    RenderTest::TearDown();
  }
  static Image renderReference(const std::string& patch, const std::shared_ptr<const Environment>& env,
                               const std::shared_ptr<const ModelData>& model, uint32_t w, uint32_t h) {
    auto target = reference_->createTarget(w, h);
    FrameOptions options;
    options.environment = env;
    options.model = model;
    return imageOf(reference_->render(*target, paramsFrom(patch), options));
  }

 private:
  static std::unique_ptr<Renderer> reference_;
};
std::unique_ptr<Renderer> EnvironmentReferenceTest::reference_;

double psnrOverGeometry(const Image& a, const Image& b, const Image& depth) {
  double sum = 0.0;
  size_t n = 0;
  for (size_t i = 0; i < a.rgba.size(); i += 4) {
    if (depth.rgba[i] == 0) continue;
    for (int c = 0; c < 3; ++c) {
      const double d = double(a.rgba[i + c]) - double(b.rgba[i + c]);
      sum += d * d;
      ++n;
    }
  }
  const double mse = sum / double(std::max<size_t>(n, 1));
  return mse > 0.0 ? 10.0 * std::log10(255.0 * 255.0 / mse) : 99.0;
}

TEST_F(EnvironmentReferenceTest, PrefilteredLightMatchesTheBruteForceReference) {
  const uint32_t w = 160, h = 90;
  auto glossy = envSphereModel({{"pbrMetallicRoughness",
                                 {{"baseColorFactor", {0.8, 0.6, 0.5, 1}}, {"metallicFactor", 0}, {"roughnessFactor", 0.4}}},
                                {"extras", {{"skin", false}}}});
  const std::string patch = std::string("{") + kEnvAlone + R"(,"environment":{"id":"m","occlusion":false}})";
  const std::string depthPatch = std::string("{") + kEnvAlone + R"(,"debug":{"view":"depth"}})";
  for (const char* file : {"studio_small_03_1k.hdr", "venice_sunset_1k.hdr", "potsdamer_platz_1k.hdr"}) {
    auto env = sharedEnvironment(file);
    for (const auto& model : {std::shared_ptr<const ModelData>(), glossy}) {
      SCOPED_TRACE(std::string(file) + (model ? ", glossy sphere" : ", head"));
      Image fast = renderUnderEnvironment(patch, env, model, w, h);
      Image exact = renderReference(patch, env, model, w, h);
      Image depth = renderUnderEnvironment(depthPatch, nullptr, model, w, h);
      const double psnr = psnrOverGeometry(fast, exact, depth);
      std::printf("%s, %s: prefiltered against brute force %.1f dB\n", file, model ? "glossy sphere" : "head", psnr);
      EXPECT_GE(psnr, 35.0);
    }
  }
}

}  // namespace
}  // namespace sss::test
