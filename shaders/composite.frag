#version 450
// Composite: (scattered) diffuse + specular + bloom in linear HDR, exposure, tone mapping
// (Reinhard or Hable's filmic curve) and the sRGB transfer function, into the RGBA8 image that is read back. The debug views show one
// channel each (seed Figure 6); the view is a specialisation constant, so each is its own
// pipeline with no per-pixel branching.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(constant_id = 0) const int VIEW = 0;  // 0 final, 1 diffuse, 2 specular, 3 depth, 4 matte, 5 bloom

layout(set = 0, binding = 0) uniform sampler2D diffuse;  // a: linear depth, signed: > 0 skin, < 0 not, 0 background
layout(set = 0, binding = 1) uniform sampler2D specular;
layout(set = 0, binding = 2) uniform sampler2D bloom;  // quarter resolution, bilinear

layout(push_constant, std140) uniform Push {
  float bloomIntensity;  // 0 when bloom is off
  float depthScale;      // depth view shows d / (d + depthScale)
  float exposure;
  int tonemap;           // 0 Reinhard, 1 filmic
} pc;

vec3 tonemap(vec3 c) {
  c *= pc.exposure;
  return pc.tonemap == 1 ? tonemapFilmic(c) : tonemapReinhard(c);
}

layout(location = 0) in vec2 inUv;
layout(location = 0) out vec4 outColor;
// The same image for the anti-aliasing pass (which cannot read the image it writes):
// sRGB-encoded colour, its luma in alpha (what FXAA judges edges by).
layout(location = 1) out vec4 outLdr;

void emit(vec3 srgb) {
  outColor = vec4(srgb, 1.0);
  outLdr = vec4(srgb, dot(srgb, vec3(0.299, 0.587, 0.114)));
}

void main() {
  ivec2 px = ivec2(gl_FragCoord.xy);
  vec3 c;
  if (VIEW == 3) {
    float d = abs(texelFetch(diffuse, px, 0).a);
    emit(vec3(d / (d + pc.depthScale)));  // grows with distance, 0 = background
    return;
  }
  if (VIEW == 4) {
    emit(vec3(texelFetch(diffuse, px, 0).a > 0.0 ? 1.0 : 0.0));
    return;
  }
  if (VIEW == 1) c = texelFetch(diffuse, px, 0).rgb;
  else if (VIEW == 2) c = texelFetch(specular, px, 0).rgb;
  else if (VIEW == 5) c = textureLod(bloom, inUv, 0.0).rgb * pc.bloomIntensity;
  else c = texelFetch(diffuse, px, 0).rgb + texelFetch(specular, px, 0).rgb +
           textureLod(bloom, inUv, 0.0).rgb * pc.bloomIntensity;
  emit(srgbEncode(tonemap(c)));
}
