#version 450
// G-buffer pass (deferred MRT): diffuse irradiance times albedo, specular, linear view depth
// and the skin matte, for one point light plus a small ambient term. Diffuse and specular are
// kept apart so that only diffuse light is scattered under the skin.
#extension GL_GOOGLE_include_directive : require
#include "frame_uniforms.glsl"
#include "brdf.glsl"

layout(set = 0, binding = 1) uniform sampler2D albedoTex;  // sRGB format: reads are linear

layout(location = 0) in vec3 inWorld;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec2 inUv;
layout(location = 3) in float inViewDepth;

layout(location = 0) out vec4 outDiffuse;
layout(location = 1) out vec4 outSpecular;
layout(location = 2) out float outDepth;
layout(location = 3) out float outMatte;

void main() {
  vec3 N = normalize(inNormal);
  if (!gl_FrontFacing) N = -N;  // the head scan is open at the neck
  vec3 V = normalize(frame.cameraPos.xyz - inWorld);
  vec3 L = normalize(frame.lightPos.xyz - inWorld);

  vec3 tint = mix(vec3(1.0), frame.skinTint.rgb, object.material.y);
  vec3 albedo = texture(albedoTex, inUv).rgb * object.color.rgb * tint;
  float nDotL = max(dot(N, L), 0.0);
  vec3 light = frame.lightColor.rgb;

  outDiffuse = vec4(albedo * (light * nDotL + frame.ambient.rgb), 1.0);

  float roughness = frame.skin.x;
  float f0 = frame.skin.z;
  float spec = frame.skin.y > 0.5 ? specularGgx(N, V, L, roughness, f0)
                                  : specularBlinnPhong(N, V, L, roughness, f0);
  outSpecular = vec4(light * spec * frame.skin.w, 1.0);
  outDepth = inViewDepth;
  outMatte = object.material.x;
}
