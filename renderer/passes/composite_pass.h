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

  // `area`: only these pixels (a comparison's side: the columns it shows and FXAA reads);
  // the rest of the output keeps what it held.
  void record(FrameRecorder& rec, RenderTarget::Impl& target, const Samplers& samplers, vkx::Image& diffuse,
              vkx::Image& bloom, DebugView view, float bloomIntensity, const PostParams& post,
              std::optional<vk::Rect2D> area = {}) const;

 private:
  vk::raii::DescriptorSetLayout setLayout_;
  vk::raii::PipelineLayout layout_;
  std::array<vk::raii::Pipeline, 6> pipelines_;
};

}  // namespace sss
