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

class RenderTest : public ::testing::Test {
 public:
  static void SetUpTestSuite();
  static void TearDownTestSuite();
  void SetUp() override;
  void TearDown() override;

  // Renders the defaults patched by `patch` (a JSON object literal) at width x height.
  static Image render(const std::string& patch, uint32_t width = 192, uint32_t height = 108);
  static RenderParams paramsFrom(const std::string& patch);
  static Renderer& renderer() { return *renderer_; }

 private:
  static std::unique_ptr<Renderer> renderer_;
  uint64_t messagesBefore_ = 0;
};

}  // namespace sss::test
