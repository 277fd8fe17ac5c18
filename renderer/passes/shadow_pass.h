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
  };
  void record(FrameRecorder& rec, vkx::Image& map, const glm::mat4& viewProj, std::span<const Caster> casters,
              std::string name) const;

 private:
  vk::raii::PipelineLayout layout_;
  vk::raii::Pipeline pipeline_;
};

}  // namespace sss
