#version 450
// G-buffer depth pre-pass for alpha-masked materials (glTF alphaMode MASK, and BLEND drawn as
// MASK): the texels under the cutoff write no depth, so the shading pass (EQUAL test) sees
// what lies behind them. The same test as gbuffer_shading.glsl's.
#extension GL_GOOGLE_include_directive : require
#include "frame_uniforms.glsl"

layout(set = 0, binding = 1) uniform sampler2D albedoTex;
// The vertex stage's whole interface (gbuffer.vert, the one without the sun), though only the uv
// is read: an output nothing consumes is a validation warning.
layout(location = 0) in vec4 inWorldAndOcclusion;  // w: the vertex occlusion
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec2 inUv;
layout(location = 3) in float inViewDepth;
layout(location = 4) in vec4 inLightClip[RIG_LIGHTS];
layout(location = 7) in vec4 inLightClipN[RIG_LIGHTS];
layout(location = 10) in vec4 inTangent;

void main() {
  if (texture(albedoTex, inUv).a * object.color.a < object.surface.z) discard;
}
