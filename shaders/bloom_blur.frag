#version 450
// Bloom, step 2: one direction of a separable Gaussian at quarter resolution, 13 bilinear taps
// over +-3 sigma (constant weights, unrolled).
const int HALF_TAPS = 6;

layout(set = 0, binding = 0) uniform sampler2D src;

layout(push_constant, std140) uniform Push {
  vec2 uvPerSigma;  // one standard deviation in UV along the pass direction
} pc;

layout(location = 0) in vec2 inUv;
layout(location = 0) out vec4 outColor;

void main() {
  vec3 sum = vec3(0.0);
  float total = 0.0;
  for (int k = -HALF_TAPS; k <= HALF_TAPS; ++k) {
    float x = 3.0 * float(k) / float(HALF_TAPS);
    float w = exp(-0.5 * x * x);
    sum += w * textureLod(src, inUv + x * pc.uvPerSigma, 0.0).rgb;
    total += w;
  }
  outColor = vec4(sum / total, 1.0);
}
