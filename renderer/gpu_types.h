// std140 mirrors of the structures shaders read, each pinned by size so that a change on one
// side without the other fails to compile.
#pragma once

#include <cstdint>

#include <glm/glm.hpp>

namespace sss::gpu {

// Light slots: the rig's key, fill and rim (params.light, params.lights) in 0..kRigLights - 1,
// and an environment's sun in kSunLight. Each one's shadow coordinates come from the vertex
// stage (shaders/gbuffer_vertex.glsl; the sun's in the pipelines lit by one).
constexpr int kMaxLights = 4;
constexpr int kRigLights = 3;
constexpr int kSunLight = 3;

// shaders/frame_uniforms.glsl: Light.
struct LightUniforms {
  // xyz world; w > 0.5 when on, and the factor of its specular (1 for the rig's lights, whose
  // colour is set for their diffuse; pi for the sun, whose colour is its irradiance over pi)
  glm::vec4 position;
  // rgb colour * intensity; w > 0.5 when it has a shadow map, and the shadow filter's reach in
  // texels (1 for the rig's lights; more for a sun of a larger apparent size)
  glm::vec4 color;
  glm::mat4 shadowViewProj;
  glm::vec4 shadow;    // x near, y far, z texel size in UV, w normal offset (metres)
};
static_assert(sizeof(LightUniforms) == 112);

// shaders/frame_uniforms.glsl: FrameUniforms (set 0, binding 0 of the G-buffer pass).
struct FrameUniforms {
  glm::mat4 view;
  glm::mat4 proj;
  glm::mat4 invViewProj;  // clip (with the sample's jitter) to world: the background's directions
  glm::vec4 cameraPos;
  LightUniforms lights[kMaxLights];
  glm::vec4 ambient;
  glm::vec4 skin;      // x roughness, y brdf (0 Blinn-Phong, 1 GGX, 2 Kelemen), z F0, w specular scale
  glm::vec4 skinTint;
  glm::vec4 maps;      // x normal strength, y specular map on, z specular map scale
  glm::vec4 transmit;  // x transmittance on, y profile mm per metre of thickness
  glm::vec4 sampleJitter;  // xy shadow-filter offset in shadow-map texels (refinement sample k)
  // The environment (environment.h): x cos, y sin of its rotation (world to map, about +y),
  // z the specular cube's last level, w its intensity.
  glm::vec4 envRotation;
  // x 1 = an environment lights the frame (2: by brute force, RendererConfig::
  // environmentReference), y 1 = the model's occlusion of it, z the background
  // (0 solid, 1 the map, 2 blurred), w the blurred background's level of the specular cube.
  glm::vec4 envSettings;
};
static_assert(sizeof(FrameUniforms) == 192 + 16 + 4 * 112 + 8 * 16);

// shaders/shadow.vert: Push.
struct ShadowPush {
  glm::mat4 modelViewProj;
};
static_assert(sizeof(ShadowPush) == 64);
// shaders/shadow_mask.vert / .frag: Push of alpha-masked casters.
struct ShadowMaskPush {
  glm::mat4 modelViewProj;
  glm::vec4 mask;  // x alpha cutoff, y the material's base-colour alpha factor
};
static_assert(sizeof(ShadowMaskPush) == 80);

// shaders/frame_uniforms.glsl: ObjectConstants (push constants of the G-buffer pass).
struct ObjectConstants {
  glm::mat4 model;
  glm::vec4 color;
  glm::vec4 material;  // x matte, y skin shading, z specular map, w normal map
  glm::vec4 surface{1.0f, -1.0f, 0.0f, 0.0f};  // x normal scale, y roughness, z alpha cutoff, w metallic
  glm::vec4 textures{0.0f};  // x occlusion strength (0: no map), y metallic-roughness map, z file tangents
};
// 128 bytes: the push-constant size every Vulkan device offers.
static_assert(sizeof(ObjectConstants) == 128);

// shaders/sss_separable.frag: Kernel (binding 3) and Push.
constexpr int kMaxKernelTaps = 25;
struct SeparableKernel {
  glm::vec4 taps[kMaxKernelTaps];  // rgb weight, a offset in profile millimetres
};
static_assert(sizeof(SeparableKernel) == 400);
struct SeparablePush {
  glm::vec2 pxPerMmAtUnitDepth;
  float rejectPerMetre;
  float tapShift;
};
static_assert(sizeof(SeparablePush) == 16);

// shaders/sss_gaussian.frag: Push.
struct GaussianPush {
  glm::vec2 uvPerMmAtUnitDepth;
  float sigmaMm;
  float lastStep;  // 1 for the last Gaussian
  glm::vec4 weight;
  float rejectPerMetre;
  float firstStep;  // 1 for the first Gaussian (its vertical pass restores the depth in alpha)
  float maxSpacingPx;
};
static_assert(sizeof(GaussianPush) == 44);
// shaders/sss_downsample.frag: Push (the full-resolution pixels that hold valid data).
struct DownsamplePush {
  glm::ivec4 rect;  // x0, y0, x1, y1 (exclusive)
};
static_assert(sizeof(DownsamplePush) == 16);
// shaders/sss_upsample.frag: Push.
struct UpsamplePush {
  glm::vec4 wideWeight;  // rgb: the summed weights of the Gaussians blurred at low resolution
  float rejectPerMetre;
};
static_assert(sizeof(UpsamplePush) == 20);

// shaders/sss_reference.frag: Push.
struct ReferencePush {
  glm::vec2 pxPerMmAtUnitDepth;
  float sigmaMm;
  float rejectPerMetre;
  glm::vec4 weight;
};
static_assert(sizeof(ReferencePush) == 32);

// shaders/bloom_bright.frag and bloom_blur.frag: Push.
struct BloomBrightPush {
  glm::vec2 srcTexel;  // one full-resolution texel in UV
  float threshold;
  float pad = 0.0f;
};
static_assert(sizeof(BloomBrightPush) == 16);
struct BloomBlurPush {
  glm::vec2 uvPerSigma;
};
static_assert(sizeof(BloomBlurPush) == 8);

// shaders/composite.frag: Push.
struct CompositePush {
  float bloomIntensity;
  float depthScale;
  float exposure;
  int32_t tonemap;  // 0 Reinhard, 1 filmic
};
static_assert(sizeof(CompositePush) == 16);

}  // namespace sss::gpu
