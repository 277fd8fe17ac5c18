#version 450
// Progressive refinement, step 1: adds one sample to the running mean of a still's samples.
// The sample is the composite's output (tone-mapped, sRGB-encoded RGBA8), decoded to linear
// light: the mean is taken after tone mapping, in linear light, as a supersampled render that is
// box-filtered in linear light would be (a bright highlight then weighs what it shows, not its
// HDR value, so edges against it resolve), and before the sRGB encoding. The blend state makes
// the target lerp(mean, sample, 1/n).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(set = 0, binding = 0) uniform sampler2D srcSample;  // UNORM, sRGB-encoded values

layout(location = 0) in vec2 inUv;
layout(location = 0) out vec4 outMean;

void main() {
  outMean = vec4(srgbDecode(texelFetch(srcSample, ivec2(gl_FragCoord.xy), 0).rgb), 1.0);
}
