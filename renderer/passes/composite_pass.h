// Composite: diffuse (after SSS) + specular + bloom, Reinhard, sRGB, into the RGBA8 output and a
// copy for the anti-aliasing pass (target.antiAliasingSource(), luma in alpha; fxaa_pass.h);
// or one debug channel. One pipeline per debug view (specialisation constant).
#pragma once

#include <array>

#include "params.h"
#include "passes/pass_common.h"
#include "render_target.h"

namespace sss {

class CompositePass {
 public:
  explicit CompositePass(const vkx::Context& ctx);

  void record(FrameRecorder& rec, RenderTarget::Impl& target, const Samplers& samplers, vkx::Image& diffuse,
              vkx::Image& bloom, DebugView view, float bloomIntensity, const PostParams& post) const;

 private:
  vk::raii::DescriptorSetLayout setLayout_;
  vk::raii::PipelineLayout layout_;
  std::array<vk::raii::Pipeline, 6> pipelines_;
};

}  // namespace sss
