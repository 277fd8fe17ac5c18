#version 450
// Six-Gaussian SSS: the cascade's image (rgb, signed linear depth in alpha) at a quarter of the
// size per side, for the wide Gaussians, which carry only low frequencies (d'Eon et al. 2007
// blur them at reduced resolution too). Matte-aware: a low-resolution texel is the mean of the
// skin pixels of its 4x4 block (colour and depth), so neither background nor other geometry
// bleeds into the skin's colour or depth; a block without skin keeps depth 0 (not skin).
layout(set = 0, binding = 0) uniform sampler2D srcColor;  // full resolution
layout(push_constant, std140) uniform Push {
  ivec4 rect;  // the full-resolution pixels with valid data: x0, y0, x1, y1 (exclusive)
} pc;
layout(location = 0) in vec2 inUv;  // unused: fetches by gl_FragCoord (the vertex stage writes it)
layout(location = 0) out vec4 outColor;

void main() {
  ivec2 base = ivec2(gl_FragCoord.xy) * 4;
  vec3 colour = vec3(0.0);
  float depth = 0.0;
  float count = 0.0;
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) {
      ivec2 p = base + ivec2(x, y);
      if (any(lessThan(p, pc.rect.xy)) || any(greaterThanEqual(p, pc.rect.zw))) continue;
      vec4 s = texelFetch(srcColor, p, 0);
      if (s.a <= 0.0) continue;
      colour += s.rgb;
      depth += s.a;
      count += 1.0;
    }
  outColor = count > 0.0 ? vec4(colour, depth) / count : vec4(0.0);
}
