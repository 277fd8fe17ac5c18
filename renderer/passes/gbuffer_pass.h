// G-buffer pass (deferred shading, Sascha Willems' `deferred` sample shape): every object drawn
// once into two colour targets — diffuse with the linear depth signed by the skin matte in its
// alpha, and specular — with a depth buffer filled by a depth pre-pass first, so that each
// pixel is shaded once.
#pragma once

#include <span>

#include <glm/glm.hpp>

#include "gpu_types.h"
#include "passes/pass_common.h"
#include "render_target.h"

namespace sss {

class GBufferPass {
 public:
  explicit GBufferPass(const vkx::Context& ctx);

  struct Draw {
    const GpuMesh* mesh;
    gpu::ObjectConstants constants;
    const vkx::Image* albedo;     // rgb base colour (sRGB), a coverage (constants.surface.z: cutoff)
    const vkx::Image* normalMap;  // rgb tangent-space normal, a specular intensity
    // glTF maps, read where constants.textures says (null: not sampled, any image bound).
    const vkx::Image* metalRough = nullptr;
    const vkx::Image* occlusion = nullptr;
  };
  // `shadowMaps` holds one image per light slot, in SHADER_READ_ONLY layout (a 1x1 stand-in
  // for lights without a shadow). `interactive`: the interactive quality tier (one bilinear
  // shadow comparison instead of four; see gbuffer_shading.glsl). `diffuseB`: also write an A/B
  // comparison's side-B diffuse there, with the transmittance in the uniforms' transmit.zw
  // (gbuffer_compare.frag).
  void record(FrameRecorder& rec, RenderTarget::Impl& target, const Samplers& samplers,
              std::span<const Draw> draws, glm::vec3 backgroundLinear,
              std::span<vkx::Image* const, gpu::kMaxLights> shadowMaps, bool interactive = false,
              vkx::Image* diffuseB = nullptr);

 private:
  const vk::raii::Device& device_;
  vk::raii::DescriptorSetLayout setLayout_;
  vk::raii::PipelineLayout layout_;
  vk::raii::Pipeline depthPipeline_;
  vk::raii::Pipeline pipeline_;
  vk::raii::Pipeline interactivePipeline_;
  vk::raii::Pipeline maskDepthPipeline_{nullptr};
  vk::raii::Pipeline sideBPipeline_{nullptr};
  vk::raii::Pipeline interactiveSideBPipeline_{nullptr};
};

}  // namespace sss
