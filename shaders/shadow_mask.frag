#version 450
// Shadow-map pass for alpha-masked casters: a texel under the material's cutoff casts no shadow
// (the same test as the G-buffer's, gbuffer_mask.frag).
layout(set = 0, binding = 0) uniform sampler2D baseColor;
layout(location = 0) in vec2 inUv;

layout(push_constant, std140) uniform Push {
  mat4 modelViewProj;
  vec4 mask;  // x cutoff, y alpha factor
} pc;

void main() {
  if (texture(baseColor, inUv).a * pc.mask.y < pc.mask.x) discard;
}
