#version 450
// Shadow-map pass: depth of the scene as one light sees it (no fragment stage).
layout(location = 0) in vec3 inPosition;

layout(push_constant, std140) uniform Push {
  mat4 modelViewProj;
} pc;

void main() { gl_Position = pc.modelViewProj * vec4(inPosition, 1.0); }
