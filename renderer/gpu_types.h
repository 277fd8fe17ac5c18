// std140 mirrors of the structures shaders read, each pinned by size so that a change on one
// side without the other fails to compile.
#pragma once

#include <glm/glm.hpp>

namespace sss::gpu {

// shaders/frame_uniforms.glsl: FrameUniforms (set 0, binding 0 of the G-buffer pass).
struct FrameUniforms {
  glm::mat4 view;
  glm::mat4 proj;
  glm::vec4 cameraPos;
  glm::vec4 lightPos;
  glm::vec4 lightColor;
  glm::vec4 ambient;
  glm::vec4 skin;  // x roughness, y brdf (0 Blinn-Phong, 1 GGX), z F0, w specular scale
  glm::vec4 skinTint;
};
static_assert(sizeof(FrameUniforms) == 224);

// shaders/frame_uniforms.glsl: ObjectConstants (push constants of the G-buffer pass).
struct ObjectConstants {
  glm::mat4 model;
  glm::vec4 color;
  glm::vec4 material;  // x matte, y skin tint applies
};
static_assert(sizeof(ObjectConstants) == 96);

// shaders/sss_separable.frag: Kernel (binding 3) and Push.
constexpr int kMaxKernelTaps = 25;
struct SeparableKernel {
  glm::vec4 taps[kMaxKernelTaps];  // rgb weight, a offset in profile millimetres
};
static_assert(sizeof(SeparableKernel) == 400);
struct SeparablePush {
  glm::vec2 uvPerMmAtUnitDepth;
};
static_assert(sizeof(SeparablePush) == 8);

// shaders/sss_gaussian.frag: Push.
struct GaussianPush {
  glm::vec2 uvPerMmAtUnitDepth;
  float sigmaMm;
  float lastStep;  // 1 for the last Gaussian
  glm::vec4 weight;
};
static_assert(sizeof(GaussianPush) == 32);

// shaders/bloom_bright.frag and bloom_blur.frag: Push.
struct BloomBrightPush {
  float threshold;
};
static_assert(sizeof(BloomBrightPush) == 4);
struct BloomBlurPush {
  glm::vec2 uvPerSigma;
};
static_assert(sizeof(BloomBlurPush) == 8);

// shaders/composite.frag: Push.
struct CompositePush {
  float bloomIntensity;
  float depthScale;
};
static_assert(sizeof(CompositePush) == 8);

}  // namespace sss::gpu
