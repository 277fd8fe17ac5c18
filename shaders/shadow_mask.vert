#version 450
// Shadow-map pass for alpha-masked casters (glTF MASK / BLEND materials: lashes, hair cards):
// the position and the uv, which shadow_mask.frag needs to cut out the transparent texels.
layout(location = 0) in vec3 inPosition;
layout(location = 2) in vec2 inUv;
layout(location = 0) out vec2 outUv;

layout(push_constant, std140) uniform Push {
  mat4 modelViewProj;
  vec4 mask;  // x cutoff, y alpha factor
} pc;

void main() {
  outUv = inUv;
  gl_Position = pc.modelViewProj * vec4(inPosition, 1.0);
}
