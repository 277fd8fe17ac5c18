#version 450
// Progressive refinement, step 2: the running mean of the samples (linear light, tone-mapped)
// encoded to sRGB into the RGBA8 image that is read back.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(set = 0, binding = 0) uniform sampler2D mean;  // RGBA16F

layout(location = 0) in vec2 inUv;
layout(location = 0) out vec4 outColor;

void main() {
  outColor = vec4(srgbEncode(texelFetch(mean, ivec2(gl_FragCoord.xy), 0).rgb), 1.0);
}
