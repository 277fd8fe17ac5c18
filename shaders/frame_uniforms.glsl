// Per-frame and per-object data of the G-buffer pass. Mirrors gpu_types.h (FrameUniforms,
// LightUniforms, ObjectConstants); sizes are pinned there with static_assert.
#ifndef SSS_FRAME_UNIFORMS_GLSL
#define SSS_FRAME_UNIFORMS_GLSL

// Light slots (gpu_types.h): the rig's three in 0..RIG_LIGHTS - 1 and an environment's sun in
// SUN_LIGHT. The vertex stage gives each one's shadow coordinates (gbuffer_vertex.glsl).
const int MAX_LIGHTS = 4;
const int RIG_LIGHTS = 3;  // gpu::kRigLights
const int SUN_LIGHT = 3;   // the environment's sun's slot (gpu::kSunLight)

struct Light {
  vec4 position;        // xyz world; w > 0.5 when on: its specular factor (1, or pi for the sun)
  vec4 color;           // rgb = colour * intensity; w > 0.5 with a shadow map: its filter reach in texels
  mat4 shadowViewProj;  // world -> the light's clip space (depth 0..1)
  vec4 shadow;          // x near, y far (metres), z one texel in UV, w normal offset (metres)
};

layout(set = 0, binding = 0, std140) uniform FrameUniforms {
  mat4 view;
  mat4 proj;
  mat4 invViewProj;  // clip (with the sample's jitter) to world: the background's directions
  vec4 cameraPos;   // xyz world
  Light lights[MAX_LIGHTS];
  vec4 ambient;     // rgb
  vec4 skin;        // x roughness, y brdf (0 Blinn-Phong, 1 GGX, 2 Kelemen), z F0, w specular scale
  vec4 skinTint;    // rgb Fitzpatrick tint applied to the head's albedo
  vec4 maps;        // x normal-map strength, y 1 = specular map on, z specular map scale (1 / mean)
  vec4 transmit;    // x 1 = transmittance on, y profile millimetres per metre of thickness
  vec4 sampleJitter;  // xy shadow-filter offset in shadow-map texels (0 for a still's first sample)
  vec4 envRotation;   // x cos, y sin (world to map, about +y), z the specular cube's last level, w intensity
  vec4 envSettings;   // x on, y occlusion, z background (0 solid, 1 map, 2 blurred), w the blurred level
} frame;

// A direction of the world in the environment map's frame (about +y by -rotation).
vec3 toEnvironment(vec3 d) {
  float c = frame.envRotation.x, s = frame.envRotation.y;
  return vec3(c * d.x - s * d.z, d.y, s * d.x + c * d.z);
}

layout(push_constant, std140) uniform ObjectConstants {
  mat4 model;
  vec4 color;     // rgb albedo multiplier
  // x matte (1 = skin: SSS), y skin shading (tint, transmittance), z specular map in the normal
  // map's alpha (the built-in head), w normal map
  vec4 material;
  // x normal-map scale, y roughness (< 0: the session's skin parameters; >= 0: a non-skin glTF
  // material, GGX), z alpha cutoff (0: opaque), w metallic
  vec4 surface;
  // x occlusion-map strength (0: none), y metallic-roughness map on, z the vertices' tangents
  // (a glTF file's TANGENT) instead of the per-pixel frame
  vec4 textures;
} object;

#endif
