// Six-Gaussian SSS (d'Eon et al. 2007): the sum-of-Gaussians diffusion profile as a cascade of
// six separable blurs, 12 passes instead of the seed's 20. Each step blurs the previous step's
// result by the variance difference; each vertical pass also adds its weighted result into the
// accumulation target, so no clear, accumulation or copy passes are needed. The accumulation
// target is the diffuse image itself: only the first step reads it, before the first vertical
// pass starts accumulating into it.
#pragma once

#include <array>

#include <glm/glm.hpp>

#include "passes/pass_common.h"
#include "render_target.h"
#include "view_setup.h"

namespace sss {

class SssSixGaussianPass {
 public:
  explicit SssSixGaussianPass(const vkx::Context& ctx);

  // Blurs target.diffuse in place within `rect` (sssPixelRect with passReachMm()), through
  // target.sssA and target.sssB (allocate it first: RenderTarget::Impl::sixGaussianScratch).
  // rejectPerMetre > 0 follows the surface.
  void record(FrameRecorder& rec, RenderTarget::Impl& target, const Samplers& samplers, glm::vec2 uvPerMm,
              float rejectPerMetre, const PixelRect& rect) const;

  // The farthest one pass reads, in profile mm: 3 sigma of the largest variance step.
  static float passReachMm();

 private:
  vk::raii::DescriptorSetLayout setLayout_;
  vk::raii::PipelineLayout layout_;
  // [5 or 9 taps][follow surface]
  using Variants = std::array<std::array<vk::raii::Pipeline, 2>, 2>;
  Variants horizontal_{{{nullptr, nullptr}, {nullptr, nullptr}}};
  Variants verticalAccumulate_{{{nullptr, nullptr}, {nullptr, nullptr}}};
};

}  // namespace sss
