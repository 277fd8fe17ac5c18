#version 450
// Separable screen-space subsurface scattering (Jimenez et al. 2015, SeparableSSS.h): one
// direction of the two-pass blur of the diffuse light with a sum-of-Gaussians kernel, only where
// matte = 1 (linear depth > 0: the matte is its sign, and the depth is the colour's alpha). The
// step is scaled by 1 / linear depth so that the kernel covers a fixed distance on the skin, not
// on the screen.
//
// Taps are texel fetches at whole pixels (a filtered tap costs about 2.5 times as much on a CPU
// device): each tap's position is floor(offset + tapShift). tapShift 0.5 rounds to the nearest
// pixel (a still); refinement samples draw tapShift uniformly from [0, 1), so that on average a
// tap lands on each of the two pixels around its position in the proportion a bilinear tap
// would weigh them: the samples' mean converges to the filtered kernel.
//
// Follow surface (halo control, after Unreal's rather than the demo's): a sample off the skin
// or across a depth step gets weight 0 (fading out over a depth difference of 1 / rejectPerMetre)
// and the accepted weights are renormalised per channel, so neither the background nor a nearer
// object bleeds into skin, and no rejected sample is replaced by a copy of the centre.

layout(constant_id = 0) const int KERNEL_TAPS = 11;  // unrolled at pipeline creation
layout(constant_id = 1) const int FOLLOW_SURFACE = 1;
const int MAX_TAPS = 25;

layout(set = 0, binding = 0) uniform sampler2D srcColor;  // rgb diffuse, a signed linear depth
layout(set = 0, binding = 3, std140) uniform Kernel {
  vec4 taps[MAX_TAPS];  // rgb weight, a offset (profile millimetres); taps[0] is the centre
} kernel;

layout(push_constant, std140) uniform Push {
  vec2 pxPerMmAtUnitDepth;  // pixels of one profile millimetre at depth 1, along the pass direction
  float rejectPerMetre;     // follow surface: weight falls by this much per metre of depth difference
  float tapShift;           // added to each tap's pixel offset before it is floored
} pc;

layout(location = 0) in vec2 inUv;
layout(location = 0) out vec4 outColor;

void main() {
  ivec2 px = ivec2(gl_FragCoord.xy);
  vec4 centre = texelFetch(srcColor, px, 0);
  float depth = centre.a;
  if (depth <= 0.0) {
    outColor = centre;  // background and non-skin objects are left untouched
    return;
  }
  ivec2 last = textureSize(srcColor, 0) - 1;
  vec2 step = pc.pxPerMmAtUnitDepth / depth;
  vec3 sum = centre.rgb * kernel.taps[0].rgb;
  vec3 weights = kernel.taps[0].rgb;
  for (int i = 1; i < KERNEL_TAPS; ++i) {
    ivec2 tap = clamp(px + ivec2(floor(kernel.taps[i].a * step + pc.tapShift)), ivec2(0), last);
    vec4 s = texelFetch(srcColor, tap, 0);
    vec3 w = kernel.taps[i].rgb;
    if (FOLLOW_SURFACE == 1) w *= s.a > 0.0 ? 1.0 - clamp(pc.rejectPerMetre * abs(s.a - depth), 0.0, 1.0) : 0.0;
    sum += w * s.rgb;
    weights += w;
  }
  outColor = vec4(FOLLOW_SURFACE == 1 ? sum / weights : sum, depth);
}
