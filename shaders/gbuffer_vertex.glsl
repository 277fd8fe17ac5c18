// G-buffer pass, vertex stage (gbuffer.vert; gbuffer_environment.vert with ENVIRONMENT_VARYINGS,
// gbuffer_sun.vert with SUN_VARYINGS too): world position, normal, linear view depth, and each
// light's clip coordinates of the point and its normal (for shadows and thickness); under an
// environment, its irradiance at the vertex normal. (The normal map's tangent frame is built per
// pixel in gbuffer_shading.glsl; see cotangentFrame.)
#include "frame_uniforms.glsl"

// 1 for the depth pre-pass, which has no fragment stage: only gl_Position is needed.
layout(constant_id = 0) const int DEPTH_ONLY = 0;
// 1 for a skin material's draw (gbuffer_shading.glsl's MATERIAL bit 16), the one draw whose
// fragment stage reads the environment's irradiance from here (ENVIRONMENT_VARYINGS).
layout(constant_id = 1) const int SKIN = 0;

layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec2 inUv;
layout(location = 3) in vec4 inTangent;  // xyz tangent, w bitangent sign (a glTF file's TANGENT)
layout(location = 4) in float inOcclusion;  // baked per vertex (scene/occlusion.h)

layout(location = 0) out vec4 outWorld;  // w: the vertex's occlusion (interpolated with the position)
layout(location = 1) out vec3 outNormal;
layout(location = 2) out vec2 outUv;
layout(location = 3) out float outViewDepth;
// Each light's clip-space position of this point and of its normal direction (w = 0): linear in
// the vertex, so interpolating them is exact, and the fragment stage needs no matrix per light.
layout(location = 4) out vec4 outLightClip[RIG_LIGHTS];
layout(location = 7) out vec4 outLightClipN[RIG_LIGHTS];
layout(location = 10) out vec4 outTangent;
#ifdef SUN_VARYINGS
// The environment's sun's, in the pipelines that light with one (gbuffer_pass.cpp): its matrix
// per pixel cost about 2 % of a sunny frame. In a vertex stage of their own: as outputs of the
// one stage every pipeline uses, the frames without a sun, which never read them, cost about
// 1 % more.
layout(location = 11) out vec4 outSunClip;
layout(location = 12) out vec4 outSunClipN;
#endif
#ifdef ENVIRONMENT_VARYINGS
// The environment's irradiance (E / pi) at the vertex normal, and the slope of its luminance,
// relative to itself, as the normal tilts (world space, across the normal): the fragment stage
// follows the normal map's tilt from these to first order (gbuffer_shading.glsl,
// environmentIrradiance; environment.h, irradianceAtMappedNormal).
layout(set = 0, binding = 12) uniform samplerCube envIrradiance;
layout(location = 13) out vec3 outIrradiance;
layout(location = 14) out vec3 outIrradianceSlope;
#endif

void main() {
  // `precise`: the depth pre-pass (gbuffer.vert without a fragment stage) and the shading pass
  // (gbuffer.vert, or gbuffer_sun.vert: the same expressions) must compute bit-identical
  // positions for the EQUAL depth test; no contraction into FMAs that one compilation might do
  // and the other not. (`invariant gl_Position` would say the
  // same, but Mesa 22's SPIR-V front end warns about it on the gl_PerVertex member.)
  precise vec4 world = object.model * vec4(inPosition, 1.0);
  precise vec4 viewPos = frame.view * world;
  precise vec4 position = frame.proj * viewPos;
  gl_Position = position;
  if (DEPTH_ONLY == 1) return;
  outWorld = vec4(world.xyz, inOcclusion);
  // Model matrices are rotation + uniform scale + translation, so mat3(model) keeps normals
  // perpendicular; the fragment stage renormalises.
  outNormal = mat3(object.model) * inNormal;
  outUv = inUv;
  outTangent = vec4(mat3(object.model) * inTangent.xyz, inTangent.w);
  outViewDepth = -viewPos.z;
  for (int i = 0; i < RIG_LIGHTS; ++i) {
    outLightClip[i] = frame.lights[i].shadowViewProj * world;
    outLightClipN[i] = frame.lights[i].shadowViewProj * vec4(outNormal, 0.0);
  }
#ifdef SUN_VARYINGS
  outSunClip = frame.lights[SUN_LIGHT].shadowViewProj * world;
  outSunClipN = frame.lights[SUN_LIGHT].shadowViewProj * vec4(outNormal, 0.0);
#endif
#ifdef ENVIRONMENT_VARYINGS
  outIrradiance = vec3(0.0);
  outIrradianceSlope = vec3(0.0);
  if (SKIN == 0) return;  // other materials read the cube per pixel
  // Forward differences over a quarter radian (14 degrees, a normal map's typical tilt) along
  // two directions across the normal.
  vec3 n = normalize(outNormal);
  vec3 t1 = normalize(cross(abs(n.y) < 0.9 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0), n));
  vec3 t2 = cross(n, t1);
  const float tilt = 0.25, across = sin(tilt), along = cos(tilt);
  const vec3 luminance = vec3(0.2126, 0.7152, 0.0722);
  outIrradiance = textureLod(envIrradiance, toEnvironment(n), 0.0).rgb;
  float l0 = max(dot(outIrradiance, luminance), 1e-6);
  float l1 = dot(textureLod(envIrradiance, toEnvironment(along * n + across * t1), 0.0).rgb, luminance);
  float l2 = dot(textureLod(envIrradiance, toEnvironment(along * n + across * t2), 0.0).rgb, luminance);
  outIrradianceSlope = ((l1 - l0) * t1 + (l2 - l0) * t2) / (across * l0);
#endif
}
