// G-buffer pass (deferred shading, Sascha Willems' `deferred` sample shape): every object drawn
// once into two colour targets — diffuse with the linear depth signed by the skin matte in its
// alpha, and specular — with a depth buffer filled by a depth pre-pass first, so that each
// pixel is shaded once.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <unordered_map>

#include <glm/glm.hpp>

#include "gpu_types.h"
#include "passes/pass_common.h"
#include "render_target.h"

namespace sss {

// The G-buffer shader's specialisation (gbuffer_shading.glsl: SKIN_BRDF, LIGHT0..2, TRANSMIT,
// MATERIAL, INTERACTIVE) for one frame's uniforms and one draw's constants, packed in a key.
struct GBufferVariant {
  int skinBrdf = 1;                              // 0 Blinn-Phong, 1 GGX, 2 Kelemen
  std::array<int, gpu::kMaxLights> lights{};     // 0 off, 1 on, 2 on with a shadow map
  bool transmit = false;                         // some side's transmittance on
  uint32_t material = 0;                         // gbuffer_shading.glsl's MATERIAL bits
  bool interactive = false;
  bool sideB = false;                            // gbuffer_compare.frag
  int environment = 0;                           // 1 an environment lights the frame, 2 by brute force

  // `sideB`: the uniforms of a comparison whose A pass also writes B's diffuse (transmit.zw).
  static GBufferVariant of(const gpu::FrameUniforms& frame, const gpu::ObjectConstants& object, bool interactive,
                           bool sideB);
  uint32_t key() const;
};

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
  // The environment's images the G-buffer samples (stand-ins when none lights the frame): the
  // irradiance and specular cubes, and the split-sum table. `specularAtSkin`: the specular cube
  // at the level of detail of the frame's skin roughness, one level, read by every draw that
  // shades with it (all but glTF materials with their own roughness, which read the chain).
  struct EnvironmentImages {
    const vkx::Image* irradiance;
    const vkx::Image* specular;
    const vkx::Image* specularAtSkin;
    const vkx::Image* dfg;
    const vkx::Image* map;  // the equirectangular map, for the brute-force reference only
  };
  // `shadowMaps` holds one image per light slot, in SHADER_READ_ONLY layout (a 1x1 stand-in
  // for lights without a shadow). `interactive`: the interactive quality tier (one bilinear
  // shadow comparison instead of four; see gbuffer_shading.glsl). `diffuseB`: also write an A/B
  // comparison's side-B diffuse there, with the transmittance in the uniforms' transmit.zw
  // (gbuffer_compare.frag).
  // `frame`: what target.frameUniforms holds (it picks the pipeline variant with each draw).
  void record(FrameRecorder& rec, RenderTarget::Impl& target, const Samplers& samplers,
              std::span<const Draw> draws, const gpu::FrameUniforms& frame, glm::vec3 backgroundLinear,
              std::span<vkx::Image* const, gpu::kMaxLights> shadowMaps, const EnvironmentImages& environment,
              bool interactive = false, vkx::Image* diffuseB = nullptr);
  // Makes the variant's pipeline now instead of at its first draw (the default frame's, at
  // start-up: creating one took lavapipe 12-14 ms here).
  void prepare(const GBufferVariant& variant);

 private:
  const vk::raii::Device& device_;
  vk::raii::DescriptorSetLayout setLayout_;
  vk::raii::PipelineLayout layout_;
  vk::raii::Pipeline depthPipeline_;
  vk::raii::Pipeline maskDepthPipeline_{nullptr};
  // By GBufferVariant::key, made on first use; a session that changes the BRDF or turns a light
  // off pays one compile, and the pipeline stays for the next time.
  std::unordered_map<uint32_t, vk::raii::Pipeline> pipelines_;
  const vk::raii::Pipeline& pipelineFor(const GBufferVariant& variant);
};

}  // namespace sss
