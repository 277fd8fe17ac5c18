#version 450
// The environment behind the model (environment.background "environment" or "blurred"): drawn
// into the G-buffer's diffuse where no geometry is (a depth test against the cleared depth), so
// that bloom, exposure and tone mapping treat it as the rest of the frame. Its alpha stays 0:
// the SSS passes read that as "no geometry".
#extension GL_GOOGLE_include_directive : require
#include "frame_uniforms.glsl"

layout(set = 0, binding = 1) uniform sampler2D envMap;        // the equirectangular map, sharp
layout(set = 0, binding = 2) uniform samplerCube envSpecular;  // its prefiltered levels (blurred)

layout(location = 0) in vec2 inUv;
layout(location = 0) out vec4 outDiffuse;

const float PI = 3.14159265358979;

void main() {
  vec4 far = frame.invViewProj * vec4(inUv * 2.0 - 1.0, 1.0, 1.0);
  vec3 d = normalize(far.xyz / far.w - frame.cameraPos.xyz);
  d = toEnvironment(d);
  vec3 radiance;
  if (frame.envSettings.z > 1.5) {
    radiance = textureLod(envSpecular, d, frame.envSettings.w).rgb;
  } else {
    // u = atan2(z, x) / 2pi + 0.5, v = 0.5 - asin(y) / pi (proto/protocol.md).
    vec2 uv = vec2(atan(d.z, d.x) / (2.0 * PI) + 0.5, 0.5 - asin(clamp(d.y, -1.0, 1.0)) / PI);
    radiance = textureLod(envMap, uv, 0.0).rgb;
  }
  outDiffuse = vec4(radiance * frame.envRotation.w, 0.0);
}
