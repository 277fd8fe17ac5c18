#version 450
// Bloom, step 1: bright pass at quarter resolution (a 4x4 box of full-resolution pixels per
// texel, from four bilinear taps); what exceeds the threshold (by luminance) glows.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(set = 0, binding = 0) uniform sampler2D diffuse;   // after SSS, linear HDR
layout(set = 0, binding = 1) uniform sampler2D specular;

layout(push_constant, std140) uniform Push {
  vec2 srcTexel;  // one full-resolution texel in UV
  float threshold;
} pc;

layout(location = 0) in vec2 inUv;
layout(location = 0) out vec4 outColor;

void main() {
  // The target is a quarter of the source per side: four bilinear taps, one texel off the
  // block's centre diagonally, average its 4x4 source texels (one tap would see a quarter of
  // them and let small highlights flicker as the view moves).
  vec3 c = vec3(0.0);
  for (int i = 0; i < 4; ++i) {
    vec2 uv = inUv + pc.srcTexel * vec2((i & 1) == 0 ? -1.0 : 1.0, (i & 2) == 0 ? -1.0 : 1.0);
    c += textureLod(diffuse, uv, 0.0).rgb + textureLod(specular, uv, 0.0).rgb;
  }
  c *= 0.25;
  float l = luminance(c);
  outColor = vec4(c * (max(l - pc.threshold, 0.0) / max(l, 1e-4)), 1.0);
}
