// Shared set-up of the rendering tests: one Renderer per test binary (pipeline creation on
// lavapipe takes seconds), validation forced on, and a check after every test that the
// validation layer stayed silent.
#pragma once

#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "params.h"
#include "renderer.h"

namespace sss::test {

struct Image {
  uint32_t width = 0, height = 0;
  std::vector<uint8_t> rgba;
  const uint8_t* px(uint32_t x, uint32_t y) const { return &rgba[(size_t(y) * width + x) * 4]; }
  bool operator==(const Image&) const = default;
};

// A copy of a frame's pixels (Frame::rgba lives only until the target's render after next).
inline Image imageOf(const Frame& f) { return {f.width, f.height, std::vector<uint8_t>(f.rgba, f.rgba + f.sizeBytes())}; }

// The frame's pass list has a pass of that name (one skipped shows as absent).
inline bool hasPass(const Frame& f, const std::string& name) {
  for (const auto& p : f.passes)
    if (p.name == name) return true;
  return false;
}

class RenderTest : public ::testing::Test {
 public:
  static void SetUpTestSuite();
  static void TearDownTestSuite();
  void SetUp() override;
  void TearDown() override;

  // Renders the defaults patched by `patch` (a JSON object literal) at width x height, as a still
  // of `samples` refinement samples (FrameOptions::samples).
  static Image render(const std::string& patch, uint32_t width = 192, uint32_t height = 108, uint32_t samples = 1);
  static RenderParams paramsFrom(const std::string& patch);
  static Renderer& renderer() { return *renderer_; }

 private:
  static std::unique_ptr<Renderer> renderer_;
  uint64_t messagesBefore_ = 0;
};

// Luminance of an 8-bit sRGB pixel (integer Rec. 709 weights), for comparisons between images.
// Separate matte and depth renders tell which pixels are skin, non-skin geometry or background.
struct Classes {
  std::vector<uint8_t> matte;  // 255 skin
  std::vector<uint8_t> depth;  // > 0 geometry
};

inline int lum(const uint8_t* p) { return (p[0] * 54 + p[1] * 183 + p[2] * 19) >> 8; }

// `open` is a patch without its closing brace; the debug view is appended last so that it wins.
inline Classes classify(const std::string& open, uint32_t w, uint32_t h) {
  Image matte = RenderTest::render(open + R"(,"debug":{"view":"matte"}})", w, h);
  Image depth = RenderTest::render(open + R"(,"debug":{"view":"depth"}})", w, h);
  Classes c;
  for (size_t i = 0; i < size_t(w) * h; ++i) {
    c.matte.push_back(matte.rgba[i * 4]);
    c.depth.push_back(depth.rgba[i * 4]);
  }
  return c;
}


// Skin pixels darkened by SSS per silhouette pixel at a camera distance: the blur's reach in
// pixels as the seed's halo shows it (render_fixture.cpp).
double silhouetteBandWidth(double distance, bool followSurface);

}  // namespace sss::test
