// Golden-image tests (Filament's habit): each optimisation of the pipeline (depth pre-pass,
// SSS limited to the skin's rectangle, compact formats, ...) must leave the image as the
// unoptimised renderer drew it, within a tolerance that lets filtering details move but not a
// feature disappear. The references are in golden/ (see its README).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <stb_image.h>

#include "render_fixture.h"

namespace sss::test {
namespace {

struct GoldenCase {
  const char* name;
  const char* patch;
};

// The --set arguments of golden/README.md, as patches.
const GoldenCase kCases[] = {
    {"separable", "{}"},
    {"six_gaussian", R"({"sss":{"mode":"six_gaussian"}})"},
    {"sss_off", R"({"sss":{"enabled":false}})"},
    {"objects_below", R"({"scene":{"sphere":true,"teapot":true},"camera":{"yaw":35,"pitch":-20}})"},
    {"close_diffuse", R"({"camera":{"distance":0.3,"yaw":-60},"debug":{"view":"diffuse"}})"},
};

// The goldens predate post.aa and keep testing the rest of the pipeline: they render with
// "none" (the composite's image, unchanged by the anti-aliasing pass); anti_aliasing_test.cpp
// tests FXAA itself.
std::string withoutAntiAliasing(const char* patch) {
  nlohmann::json j = nlohmann::json::parse(patch);
  j["post"]["aa"] = "none";
  return j.dump();
}

Image loadPng(const std::filesystem::path& file) {
  int w = 0, h = 0, n = 0;
  unsigned char* data = stbi_load(file.c_str(), &w, &h, &n, 4);
  if (!data) return {};
  Image img{uint32_t(w), uint32_t(h), std::vector<uint8_t>(data, data + size_t(w) * h * 4)};
  stbi_image_free(data);
  return img;
}

struct Difference {
  double mean = 0;        // mean absolute difference per channel, in 8-bit levels
  double overFraction = 0;  // fraction of pixels whose largest channel difference exceeds 24
  int max = 0;
};

constexpr double kMaxMean = 0.5;
constexpr double kMaxOverFraction = 0.001;

Difference compare(const Image& a, const Image& b) {
  Difference d;
  size_t over = 0, pixels = size_t(a.width) * a.height;
  double sum = 0;
  for (size_t i = 0; i < pixels; ++i) {
    int worst = 0;
    for (int c = 0; c < 3; ++c) {
      int diff = std::abs(int(a.rgba[i * 4 + c]) - int(b.rgba[i * 4 + c]));
      sum += diff;
      worst = std::max(worst, diff);
    }
    d.max = std::max(d.max, worst);
    if (worst > 24) ++over;
  }
  d.mean = sum / double(pixels * 3);
  d.overFraction = double(over) / double(pixels);
  return d;
}

class GoldenTest : public RenderTest, public ::testing::WithParamInterface<GoldenCase> {};

TEST_P(GoldenTest, MatchesTheUnoptimisedRendererWithinTolerance) {
  const GoldenCase& c = GetParam();
  Image golden = loadPng(std::filesystem::path(SSS_SOURCE_DIR) / "tests/render/golden" / (std::string(c.name) + ".png"));
  ASSERT_EQ(golden.width, 480u) << "missing or unreadable golden image " << c.name;
  Image now = render(withoutAntiAliasing(c.patch), golden.width, golden.height);
  Difference d = compare(now, golden);
  std::printf("golden %-14s mean |diff| %.3f levels, %.4f%% of pixels off by > 24, max %d\n", c.name, d.mean,
              d.overFraction * 100.0, d.max);
  // Texture filtering and pass-order changes move single texels; a lost feature (no SSS, no
  // specular, a missing object, holes) moves thousands of pixels by far more.
  EXPECT_LT(d.mean, kMaxMean);
  EXPECT_LT(d.overFraction, kMaxOverFraction);
}

INSTANTIATE_TEST_SUITE_P(Pipeline, GoldenTest, ::testing::ValuesIn(kCases),
                         [](const auto& info) { return std::string(info.param.name); });

// The comparison itself must be able to fail: SSS off against the separable golden image.
TEST_F(RenderTest, GoldenComparisonDetectsAMissingEffect) {
  Image golden = loadPng(std::filesystem::path(SSS_SOURCE_DIR) / "tests/render/golden/separable.png");
  ASSERT_EQ(golden.width, 480u);
  Image off = render(withoutAntiAliasing(R"({"sss":{"enabled":false}})"), golden.width, golden.height);
  Difference d = compare(off, golden);
  std::printf("SSS off against separable: mean |diff| %.3f levels, %.4f%% of pixels off by > 24\n", d.mean,
              d.overFraction * 100.0);
  EXPECT_TRUE(d.mean >= kMaxMean || d.overFraction >= kMaxOverFraction)
      << "the tolerance would not notice SSS switched off";
}

}  // namespace
}  // namespace sss::test
