// Six-Gaussian SSS (d'Eon et al. 2007): the sum-of-Gaussians diffusion profile as a cascade of
// six separable blurs, 12 passes instead of the seed's 20. Each step blurs the previous step's
// result by the variance difference; each vertical pass also adds its weighted result into the
// accumulation target, so no clear, accumulation or copy passes are needed.
#pragma once

#include <glm/glm.hpp>

#include "passes/pass_common.h"
#include "render_target.h"

namespace sss {

class SssSixGaussianPass {
 public:
  explicit SssSixGaussianPass(const vkx::Context& ctx);

  // Reads target.diffuse; returns target.sssAccum.
  vkx::Image& record(FrameRecorder& rec, RenderTarget::Impl& target, const Samplers& samplers,
                     glm::vec2 uvPerMm) const;

 private:
  vk::raii::DescriptorSetLayout setLayout_;
  vk::raii::PipelineLayout layout_;
  vk::raii::Pipeline horizontal_;
  vk::raii::Pipeline verticalAccumulate_;
};

}  // namespace sss
