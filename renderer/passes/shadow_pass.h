// Shadow maps: the depth of every shadow caster as a point light sees it (a perspective view
// towards the scene), one depth-only pass per light with `shadow` on. The G-buffer pass reads
// them with comparison (PCF shadows) and raw (thickness for transmittance).
#pragma once

#include <span>

#include <glm/glm.hpp>

#include "passes/pass_common.h"

namespace sss {

class ShadowPass {
 public:
  explicit ShadowPass(const vkx::Context& ctx);

  struct Caster {
    const GpuMesh* mesh;
    glm::mat4 model;
    // Alpha-masked materials: texels of `coverage` (base colour, SHADER_READ_ONLY) whose alpha
    // times `alphaFactor` is under `cutoff` cast no shadow. Null: opaque.
    const vkx::Image* coverage = nullptr;
    float cutoff = 0.0f;
    float alphaFactor = 1.0f;
  };
  // `textureSampler` samples the masked casters' coverage.
  void record(FrameRecorder& rec, vkx::Image& map, const glm::mat4& viewProj, std::span<const Caster> casters,
              std::string name, vk::Sampler textureSampler = {});

 private:
  const vk::raii::Device& device_;
  vk::raii::PipelineLayout layout_;
  vk::raii::Pipeline pipeline_;
  // Masked casters (made on first use: the built-in head has none).
  vk::raii::DescriptorSetLayout maskSetLayout_;
  vk::raii::PipelineLayout maskLayout_;
  vk::raii::Pipeline maskPipeline_{nullptr};
};

}  // namespace sss
