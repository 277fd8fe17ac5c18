// Progressive refinement of stills: each sample of a state (rendered with new sub-pixel camera
// jitter) is added to a running mean in the target's `accum` image, and the mean is resolved
// into the output that is read back. Samples are averaged after tone mapping, in linear light
// (accumulate.frag says why).
#pragma once

#include "passes/pass_common.h"
#include "render_target.h"

namespace sss {

class AccumulatePass {
 public:
  explicit AccumulatePass(const vkx::Context& ctx);

  // Adds target.ldr (the composite of sample `n` before FXAA, counting from 1) to target.accum: n = 1
  // replaces what accum held.
  void accumulate(FrameRecorder& rec, RenderTarget::Impl& target, const Samplers& samplers, uint32_t n) const;
  // target.accum -> target.output (sRGB-encoded RGBA8).
  void resolve(FrameRecorder& rec, RenderTarget::Impl& target, const Samplers& samplers) const;

 private:
  vk::raii::DescriptorSetLayout setLayout_;
  vk::raii::PipelineLayout layout_;
  vk::raii::Pipeline accumulate_;
  vk::raii::Pipeline resolve_;
};

}  // namespace sss
