// Separable SSS (Jimenez et al. 2015): horizontal then vertical blur of the diffuse target with
// the SeparableSSS kernel, scaled by linear depth, only on skin.
#pragma once

#include <glm/glm.hpp>

#include "passes/pass_common.h"
#include "render_target.h"

namespace sss {

class SssSeparablePass {
 public:
  SssSeparablePass(const vkx::Context& ctx, int kernelTaps);

  // Reads target.diffuse, writes target.sssB (via sssA). `uvPerMm` is the UV offset of one
  // profile millimetre at depth 1 along x (horizontal pass) and y (vertical pass).
  vkx::Image& record(FrameRecorder& rec, RenderTarget::Impl& target, const Samplers& samplers,
                     glm::vec2 uvPerMm) const;

 private:
  void blur(FrameRecorder& rec, RenderTarget::Impl& t, const Samplers& s, vkx::Image& src, vkx::Image& dst,
            glm::vec2 uvPerMm, const char* name) const;
  vk::raii::DescriptorSetLayout setLayout_;
  vk::raii::PipelineLayout layout_;
  vk::raii::Pipeline pipeline_;
};

}  // namespace sss
