#version 450
// Reference SSS: one direction of one Gaussian term of d'Eon's six-Gaussian diffusion profile,
// applied by brute force (renderer/passes/sss_reference_pass.h). Unlike the six-Gaussian mode's
// cascade, every term blurs the unblurred diffuse light with its own full variance, and the taps
// are texel fetches one pixel apart over +-3 sigma, so no tap skips texture detail. The tap count
// per side is capped at MAX_HALF_TAPS: beyond it (3 sigma wider than 128 pixels, a very close
// view at a large size) the taps spread evenly over +-3 sigma, 3 sigma / 128 pixels apart, so the
// cost stays bounded (2 * 128 + 1 fetches a pixel and pass).
//
// Follow surface as in sss_separable.frag: a tap off the skin or across a depth step gets weight
// 0 (fading over 1 / rejectPerMetre) and the accepted weights are renormalised.
layout(constant_id = 0) const int FOLLOW_SURFACE = 1;
// 0: horizontal pass, writes the blurred colour (depth in alpha).
// 1: vertical pass, adds weight * blurred on skin (additive blending into the accumulation).
// 2: the last term's vertical pass: accumulation + weight * blurred on skin, the input elsewhere.
layout(constant_id = 1) const int OUTPUT = 0;
const int MAX_HALF_TAPS = 128;

layout(set = 0, binding = 0) uniform sampler2D srcColor;     // rgb, a signed linear depth
layout(set = 0, binding = 1) uniform sampler2D accumulated;  // read by OUTPUT 2 only

layout(push_constant, std140) uniform Push {
  vec2 pxPerMmAtUnitDepth;  // along the pass direction (the other component 0)
  float sigmaMm;            // the term's standard deviation, profile millimetres
  float rejectPerMetre;
  vec4 weight;              // rgb weight of the term in the profile
} pc;

layout(location = 0) in vec2 inUv;  // unused: fetches by gl_FragCoord (the vertex stage writes it)
layout(location = 0) out vec4 outColor;

void main() {
  ivec2 px = ivec2(gl_FragCoord.xy);
  vec4 centre = texelFetch(srcColor, px, 0);
  float depth = centre.a;
  if (depth <= 0.0) {
    outColor = OUTPUT == 1 ? vec4(0.0) : centre;
    return;
  }
  ivec2 last = textureSize(srcColor, 0) - 1;
  ivec2 dir = pc.pxPerMmAtUnitDepth.x != 0.0 ? ivec2(1, 0) : ivec2(0, 1);
  float sigmaPx = pc.sigmaMm * abs(pc.pxPerMmAtUnitDepth.x + pc.pxPerMmAtUnitDepth.y) / depth;
  float reach = 3.0 * sigmaPx;
  int halfTaps = min(int(ceil(reach)), MAX_HALF_TAPS);
  float spacing = max(1.0, reach / float(MAX_HALF_TAPS));
  float inv2Var = 0.5 / max(sigmaPx * sigmaPx, 1e-6);
  vec3 sum = centre.rgb;
  float total = 1.0;
  for (int k = 1; k <= halfTaps; ++k) {
    float x = float(k) * spacing;
    int d = int(round(x));
    float g = exp(-x * x * inv2Var);
    for (int side = -1; side <= 1; side += 2) {
      vec4 s = texelFetch(srcColor, clamp(px + side * d * dir, ivec2(0), last), 0);
      float w = g;
      if (FOLLOW_SURFACE == 1) w *= s.a > 0.0 ? 1.0 - clamp(pc.rejectPerMetre * abs(s.a - depth), 0.0, 1.0) : 0.0;
      sum += w * s.rgb;
      total += w;
    }
  }
  vec3 blurred = sum / total;
  if (OUTPUT == 0) outColor = vec4(blurred, depth);
  else if (OUTPUT == 1) outColor = vec4(blurred * pc.weight.rgb, 0.0);
  else outColor = vec4(texelFetch(accumulated, px, 0).rgb + blurred * pc.weight.rgb, depth);
}
