// Per-frame and per-object data of the G-buffer pass. Mirrors gpu_types.h (FrameUniforms,
// ObjectConstants); sizes are pinned there with static_assert.
#ifndef SSS_FRAME_UNIFORMS_GLSL
#define SSS_FRAME_UNIFORMS_GLSL

layout(set = 0, binding = 0, std140) uniform FrameUniforms {
  mat4 view;
  mat4 proj;
  vec4 cameraPos;   // xyz world
  vec4 lightPos;    // xyz world
  vec4 lightColor;  // rgb = colour(temperature) * intensity
  vec4 ambient;     // rgb
  vec4 skin;        // x roughness, y brdf (0 Blinn-Phong, 1 GGX), z F0, w specular scale
  vec4 skinTint;    // rgb Fitzpatrick tint applied to the head's albedo
} frame;

layout(push_constant, std140) uniform ObjectConstants {
  mat4 model;
  vec4 color;     // rgb albedo multiplier
  vec4 material;  // x matte (1 = skin), y = 1 when the skin tint applies
} object;

#endif
