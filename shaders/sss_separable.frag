#version 450
// Separable screen-space subsurface scattering (Jimenez et al. 2015, SeparableSSS.h): one
// direction of the two-pass blur of the diffuse light with a sum-of-Gaussians kernel, only where
// matte = 1 (linear depth > 0: the matte is its sign). The step is scaled by 1 / linear depth so
// that the kernel covers a fixed distance on the skin, not on the screen.
//
// Follow surface (halo control, after Unreal's rather than the demo's): a sample off the skin
// or across a depth step gets weight 0 (fading out over a depth difference of 1 / rejectPerMetre)
// and the accepted weights are renormalised per channel, so neither the background nor a nearer
// object bleeds into skin, and no rejected sample is replaced by a copy of the centre.

layout(constant_id = 0) const int KERNEL_TAPS = 11;  // unrolled at pipeline creation
layout(constant_id = 1) const int FOLLOW_SURFACE = 1;
const int MAX_TAPS = 25;

layout(set = 0, binding = 0) uniform sampler2D srcColor;     // bilinear, clamp to edge
layout(set = 0, binding = 1) uniform sampler2D linearDepth;  // nearest; > 0 skin, < 0 not, 0 background
layout(set = 0, binding = 3, std140) uniform Kernel {
  vec4 taps[MAX_TAPS];  // rgb weight, a offset (profile millimetres); taps[0] is the centre
} kernel;

layout(push_constant, std140) uniform Push {
  vec2 uvPerMmAtUnitDepth;  // UV offset of one profile millimetre at depth 1, along the pass direction
  float rejectPerMetre;     // follow surface: weight falls by this much per metre of depth difference
} pc;

layout(location = 0) in vec2 inUv;
layout(location = 0) out vec4 outColor;

void main() {
  ivec2 px = ivec2(gl_FragCoord.xy);
  vec4 centre = texelFetch(srcColor, px, 0);
  float depth = texelFetch(linearDepth, px, 0).r;
  if (depth <= 0.0) {
    outColor = centre;  // background and non-skin objects are left untouched
    return;
  }
  vec2 step = pc.uvPerMmAtUnitDepth / depth;
  vec3 sum = centre.rgb * kernel.taps[0].rgb;
  vec3 weights = kernel.taps[0].rgb;
  for (int i = 1; i < KERNEL_TAPS; ++i) {
    vec2 uv = inUv + kernel.taps[i].a * step;
    vec3 w = kernel.taps[i].rgb;
    if (FOLLOW_SURFACE == 1) {
      float d = textureLod(linearDepth, uv, 0.0).r;
      float accept = d > 0.0 ? 1.0 - clamp(pc.rejectPerMetre * abs(d - depth), 0.0, 1.0) : 0.0;
      w *= accept;
    }
    sum += w * textureLod(srcColor, uv, 0.0).rgb;
    weights += w;
  }
  outColor = vec4(FOLLOW_SURFACE == 1 ? sum / weights : sum, centre.a);
}
