#version 450
// Bloom, step 1: bright pass at half resolution. One bilinear tap at the shared corner of four
// full-resolution pixels averages them; what exceeds the threshold (by luminance) glows.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(set = 0, binding = 0) uniform sampler2D diffuse;   // after SSS, linear HDR
layout(set = 0, binding = 1) uniform sampler2D specular;

layout(push_constant, std140) uniform Push {
  float threshold;
} pc;

layout(location = 0) in vec2 inUv;
layout(location = 0) out vec4 outColor;

void main() {
  vec3 c = textureLod(diffuse, inUv, 0.0).rgb + textureLod(specular, inUv, 0.0).rgb;
  float l = luminance(c);
  outColor = vec4(c * (max(l - pc.threshold, 0.0) / max(l, 1e-4)), 1.0);
}
