#version 450
// Six-Gaussian SSS: adds the wide Gaussians' weighted sum, blurred at a quarter of the size per
// side, into the full-resolution accumulation (additive blending) on skin pixels. Depth-aware
// bilinear upsampling: the four nearest low-resolution texels weigh by their bilinear weight
// times the follow-surface rule against this pixel's depth (0 off the skin), renormalised; a
// pixel that no low-resolution skin texel represents (a thin sliver of skin, a depth step) uses
// the full-resolution cascade's last image instead, so no skin pixel loses the wide terms.
layout(set = 0, binding = 0) uniform sampler2D lowSum;     // rgb sum of the wide terms, a depth
layout(set = 0, binding = 1) uniform sampler2D fullColor;  // the last full-resolution step's blur
layout(push_constant, std140) uniform Push {
  vec4 wideWeight;  // rgb: the summed profile weights of the wide terms
  float rejectPerMetre;
} pc;
layout(location = 0) in vec2 inUv;  // unused: fetches by gl_FragCoord (the vertex stage writes it)
layout(location = 0) out vec4 outAccum;

void main() {
  ivec2 px = ivec2(gl_FragCoord.xy);
  vec4 centre = texelFetch(fullColor, px, 0);
  float depth = centre.a;
  if (depth <= 0.0) {
    outAccum = vec4(0.0);
    return;
  }
  // Position in low-resolution texels; the four texels around it and their bilinear weights.
  vec2 low = (vec2(px) + 0.5) / 4.0 - 0.5;
  ivec2 p0 = ivec2(floor(low));
  vec2 f = low - vec2(p0);
  ivec2 last = textureSize(lowSum, 0) - 1;
  vec3 sum = vec3(0.0);
  float total = 0.0;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      vec4 s = texelFetch(lowSum, clamp(p0 + ivec2(i, j), ivec2(0), last), 0);
      float w = (i == 0 ? 1.0 - f.x : f.x) * (j == 0 ? 1.0 - f.y : f.y);
      w *= s.a > 0.0 ? 1.0 - clamp(pc.rejectPerMetre * abs(s.a - depth), 0.0, 1.0) : 0.0;
      sum += w * s.rgb;
      total += w;
    }
  outAccum = vec4(total > 1e-3 ? sum / total : centre.rgb * pc.wideWeight.rgb, 0.0);
}
