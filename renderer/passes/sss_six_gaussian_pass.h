// Six-Gaussian SSS (d'Eon et al. 2007): the sum-of-Gaussians diffusion profile as a cascade of
// six separable blurs, 12 passes instead of the seed's 20. Each step blurs the previous step's
// result by the variance difference; each vertical pass also adds its weighted result into the
// accumulation target, so no clear, accumulation or copy passes are needed.
#pragma once

#include <array>

#include <glm/glm.hpp>

#include "passes/pass_common.h"
#include "render_target.h"

namespace sss {

class SssSixGaussianPass {
 public:
  explicit SssSixGaussianPass(const vkx::Context& ctx);

  // Reads target.diffuse; returns target.sssAccum. rejectPerMetre > 0 follows the surface.
  vkx::Image& record(FrameRecorder& rec, RenderTarget::Impl& target, const Samplers& samplers,
                     glm::vec2 uvPerMm, float rejectPerMetre) const;

 private:
  vk::raii::DescriptorSetLayout setLayout_;
  vk::raii::PipelineLayout layout_;
  // [follow surface]
  std::array<vk::raii::Pipeline, 2> horizontal_{nullptr, nullptr};
  std::array<vk::raii::Pipeline, 2> verticalAccumulate_{nullptr, nullptr};
};

}  // namespace sss
