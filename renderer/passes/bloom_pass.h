// Bloom at quarter resolution: bright pass (luminance above a threshold), then a separable Gaussian
// of the requested radius, in linear HDR before tone mapping.
#pragma once

#include <optional>

#include "passes/pass_common.h"
#include "render_target.h"

namespace sss {

class BloomPass {
 public:
  explicit BloomPass(const vkx::Context& ctx);

  // Reads `diffuse` (after SSS) and target.specular; returns target.bloomA. `sigmaPixels` is
  // the Gaussian's standard deviation in full-resolution pixels. `shaded` (PostRects, at the
  // bloom's resolution): the bright pass runs only in `bright` and the blurs only in `blur`,
  // each clearing the rest of its target to 0, what it would write where the bright pass
  // reads nothing over the threshold; nullopt: everywhere.
  struct Area {
    vk::Rect2D bright, blur;
  };
  vkx::Image& record(FrameRecorder& rec, RenderTarget::Impl& target, const Samplers& samplers,
                     vkx::Image& diffuse, float threshold, float sigmaPixels,
                     std::optional<Area> shaded = {}) const;
  // Bloom off: clears target.bloomA to black so that the composite adds nothing.
  vkx::Image& recordCleared(FrameRecorder& rec, RenderTarget::Impl& target) const;

 private:
  vk::raii::DescriptorSetLayout brightSetLayout_;
  vk::raii::PipelineLayout brightLayout_;
  vk::raii::Pipeline bright_;
  vk::raii::DescriptorSetLayout blurSetLayout_;
  vk::raii::PipelineLayout blurLayout_;
  vk::raii::Pipeline blur_;
};

}  // namespace sss
