// G-buffer pass, vertex stage (gbuffer.vert, and gbuffer_sun.vert with SUN_VARYINGS): world
// position, normal, linear view depth, and each light's clip coordinates of the point and its
// normal (for shadows and thickness). (The normal map's tangent frame is built per pixel in
// gbuffer_shading.glsl; see cotangentFrame.)
#include "frame_uniforms.glsl"

// 1 for the depth pre-pass, which has no fragment stage: only gl_Position is needed.
layout(constant_id = 0) const int DEPTH_ONLY = 0;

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
}
