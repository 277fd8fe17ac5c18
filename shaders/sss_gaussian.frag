#version 450
// Six-Gaussian subsurface scattering (d'Eon et al. 2007): one direction of one Gaussian blur of
// the cascade. Gaussians compose by adding variances, so blurring the previous step's result by
// sqrt(v_i - v_(i-1)) yields the blur of variance v_i; the vertical pass of each step adds
// weight_i (RGB) times its result into the accumulation target (additive blending). Only where
// matte = 1 (linear depth > 0, the colour's alpha); elsewhere the input passes through (and
// accumulates to itself, the weights of each channel summing to 1). The first step's vertical
// pass also puts the depth back into the accumulation target's alpha (cleared before it).
// Taps per side: ceil(3 sigma / maxSpacingPx) pixels of the image this pass reads, at least 2 and
// at most HALF_TAPS (the wide steps run at a quarter of the frame's size, where 32 taps a side
// keep them at most 1.5 texels apart up to sigma 16 texels: no lattice of sparse taps).
layout(constant_id = 0) const int HALF_TAPS = 4;    // at most 2 * HALF_TAPS + 1 taps over +-3 sigma
layout(constant_id = 1) const int ACCUMULATE = 0;   // 1 for the vertical pass
layout(constant_id = 2) const int FOLLOW_SURFACE = 1;  // as in sss_separable.frag

layout(set = 0, binding = 0) uniform sampler2D srcColor;  // rgb diffuse, a signed linear depth

layout(push_constant, std140) uniform Push {
  vec2 uvPerMmAtUnitDepth;
  float sigmaMm;     // this step's incremental standard deviation, profile millimetres
  float lastStep;    // 1 for the last Gaussian of the cascade
  vec4 weight;       // rgb weight of this Gaussian in the profile
  float rejectPerMetre;
  float firstStep;   // 1 for the first Gaussian of the cascade
  float maxSpacingPx;  // largest tap spacing in texels of srcColor
} pc;

layout(location = 0) in vec2 inUv;
layout(location = 0) out vec4 outBlurred;
layout(location = 1) out vec4 outAccum;

void main() {
  ivec2 px = ivec2(gl_FragCoord.xy);
  vec4 centre = texelFetch(srcColor, px, 0);
  float depth = centre.a;
  vec3 result = centre.rgb;
  bool skin = depth > 0.0;
  if (skin) {
    float reachPx = 3.0 * pc.sigmaMm * length(pc.uvPerMmAtUnitDepth * vec2(textureSize(srcColor, 0))) / depth;
    int halfTaps = clamp(int(ceil(reachPx / pc.maxSpacingPx)), 2, HALF_TAPS);
    vec2 step = pc.uvPerMmAtUnitDepth * (pc.sigmaMm * 3.0 / float(halfTaps)) / depth;
    vec3 sum = vec3(0.0);
    float total = 0.0;
    for (int k = -halfTaps; k <= halfTaps; ++k) {
      float x = 3.0 * float(k) / float(halfTaps);  // in sigmas
      vec2 uv = inUv + float(k) * step;
      float w = exp(-0.5 * x * x);
      vec4 s = textureLod(srcColor, uv, 0.0);
      // (bilinear: a tap between skin and background blends their depths, which the fade rejects)
      if (FOLLOW_SURFACE == 1 && k != 0)
        w *= s.a > 0.0 ? 1.0 - clamp(pc.rejectPerMetre * abs(s.a - depth), 0.0, 1.0) : 0.0;
      sum += w * s.rgb;
      total += w;
    }
    result = sum / total;
  }
  outBlurred = vec4(result, centre.a);
  if (ACCUMULATE == 1) outAccum = vec4(skin ? result * pc.weight.rgb : centre.rgb * pc.lastStep, depth * pc.firstStep);
}
