// Composite: diffuse (after SSS) + specular + bloom, Reinhard, sRGB, into the RGBA8 output and a
// copy for the anti-aliasing pass (target.antiAliasingSource(), luma in alpha; fxaa_pass.h);
// or one debug channel. One pipeline per debug view (specialisation constant).
#pragma once

#include <array>

#include <glm/glm.hpp>

#include "params.h"
#include "passes/pass_common.h"
#include "render_target.h"

namespace sss {

class CompositePass {
 public:
  explicit CompositePass(const vkx::Context& ctx);

  // What composite.frag writes for a pixel whose G-buffer holds the background (diffuse
  // `backgroundLinear` as the half floats store it, no specular) and whose bloom is 0: the
  // output's and the anti-aliasing source's values, each rounded to its 8-bit code.
  struct Background {
    std::array<float, 4> output, ldr;
  };
  static Background background(DebugView view, const PostParams& post, glm::vec3 backgroundLinear);

  // `area`: only these pixels (a comparison's side: the columns it shows and FXAA reads);
  // the rest of the output keeps what it held. `shaded` (PostRects::composite): the shader
  // runs only there and the rest of `area` is cleared to background(view, post, background),
  // what it would have written where the bloom is 0; nullopt: it runs on all of `area`.
  // Returns the pixels shaded.
  uint64_t record(FrameRecorder& rec, RenderTarget::Impl& target, const Samplers& samplers, vkx::Image& diffuse,
                  vkx::Image& bloom, DebugView view, float bloomIntensity, const PostParams& post,
                  std::optional<vk::Rect2D> area = {}, std::optional<vk::Rect2D> shaded = {},
                  glm::vec3 backgroundLinear = glm::vec3(0.0f)) const;

 private:
  vk::raii::DescriptorSetLayout setLayout_;
  vk::raii::PipelineLayout layout_;
  std::array<vk::raii::Pipeline, 6> pipelines_;
};

}  // namespace sss
