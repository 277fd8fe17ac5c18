// G-buffer pass, fragment stage (included by gbuffer.frag, by gbuffer_compare.frag with
// SIDE_B_DIFFUSE for an A/B comparison, by their _environment twins with ENVIRONMENT_VARYINGS,
// and by their _sun twins with SUN_VARYINGS too). Deferred MRT: diffuse irradiance times albedo
// with the linear view depth signed by the skin matte in its alpha, and specular, for up to three
// point lights with PCF shadow maps plus a small ambient term, or an HDR environment
// (image-based: its irradiance cube, its GGX-prefiltered cube with the split-sum table, and its
// sun as a fourth, shadowed light). Diffuse and specular are kept apart so that only diffuse
// light is scattered under the skin. On the head: tangent-space normal map, specular map, and
// light transmitted through thin parts (Jimenez et al. 2010), added to diffuse so that the SSS
// pass blurs it too. On uploaded glTF models (docs/models.md): base colour x factor, normal map x
// scale, alpha mask; skin materials as the head, others GGX with their roughness and metallic.
#include "frame_uniforms.glsl"
#include "brdf.glsl"

layout(set = 0, binding = 1) uniform sampler2D albedoTex;    // sRGB format: reads are linear
// rgb: tangent-space normal, OpenGL (green up); a: specular intensity (the specular map, packed
// at load: one fetch for both).
layout(set = 0, binding = 2) uniform sampler2D normalTex;
// One binding per light (no sampler arrays: lavapipe cannot index them dynamically).
layout(set = 0, binding = 4) uniform sampler2DShadow shadowCompare0;  // comparison, for PCF
layout(set = 0, binding = 5) uniform sampler2DShadow shadowCompare1;
layout(set = 0, binding = 6) uniform sampler2DShadow shadowCompare2;
layout(set = 0, binding = 7) uniform sampler2D shadowDepth0;  // raw depth, for thickness
layout(set = 0, binding = 8) uniform sampler2D shadowDepth1;
layout(set = 0, binding = 9) uniform sampler2D shadowDepth2;
// glTF materials: metallic-roughness (G roughness, B metallic) and occlusion (R), linear.
layout(set = 0, binding = 10) uniform sampler2D metalRoughTex;
layout(set = 0, binding = 11) uniform sampler2D occlusionTex;
// The environment (ENVIRONMENT): irradiance over pi, the GGX-prefiltered radiance by roughness
// (frame.envRotation.z levels), and the split-sum table (rg: F0's scale and bias, by n.v and
// roughness). The sun's shadow map (light slot 3). A draw shaded with the skin's roughness, the
// same at every pixel, gets the chain's one level at that roughness as envSpecular, made for it
// and sampled without mipmaps (environment.h: specularAtLod): the read below is then bilinear,
// not trilinear, for the same value at its texels.
layout(set = 0, binding = 12) uniform samplerCube envIrradiance;
layout(set = 0, binding = 13) uniform samplerCube envSpecular;
layout(set = 0, binding = 14) uniform sampler2D envDfg;
layout(set = 0, binding = 15) uniform sampler2DShadow shadowCompare3;
layout(set = 0, binding = 16) uniform sampler2D shadowDepth3;
// ENVIRONMENT 2 only (RendererConfig::environmentReference): the map the frame is lit by, the
// sun taken out or left in as the frame's sun mode says, for the brute-force reference.
layout(set = 0, binding = 17) uniform sampler2D envMap;

// 1: the interactive quality tier (frames shown while the view moves; the still that follows
// has the full quality): one bilinear shadow comparison (2x2 texels) instead of four.
layout(constant_id = 0) const int INTERACTIVE = 0;
// What the frame's uniforms and the draw's constants hold, as specialisation constants
// (gbuffer_pass.cpp: GBufferVariant): llvmpipe runs both sides of a branch on a uniform under a
// mask, so every BRDF, each light that is off, the glTF material paths and the shadow filter
// of an unshadowed light cost as much as the one taken; a pipeline per variant runs only its
// own (the G-buffer about 25 % less, docs/performance.md). The uniforms keep the values too.
layout(constant_id = 1) const int SKIN_BRDF = 1;  // frame.skin.y: 0 Blinn-Phong, 1 GGX, 2 Kelemen
// Per light (frame.lights[i]): 0 off, 1 on, 2 on with a shadow map.
layout(constant_id = 2) const int LIGHT0 = 2;
layout(constant_id = 3) const int LIGHT1 = 1;
layout(constant_id = 4) const int LIGHT2 = 2;
layout(constant_id = 5) const int TRANSMIT = 1;  // transmittance on (frame.transmit.x, or .z for side B)
// The draw's material (object.*), bits: 1 own GGX (surface.y >= 0), 2 metallic-roughness map
// (textures.y), 4 occlusion map (textures.x > 0), 8 the file's tangents (textures.z), 16 skin
// shading (material.y), 32 normal map (material.w), 64 specular map (material.z).
layout(constant_id = 6) const int MATERIAL = 0;
const bool kOwnBrdf = (MATERIAL & 1) != 0;
const bool kMetalRoughMap = (MATERIAL & 2) != 0;
const bool kOcclusionMap = (MATERIAL & 4) != 0;
const bool kFileTangents = (MATERIAL & 8) != 0;
const bool kSkin = (MATERIAL & 16) != 0;
const bool kNormalMap = (MATERIAL & 32) != 0;
const bool kSpecularMap = (MATERIAL & 64) != 0;
layout(constant_id = 7) const int LIGHT3 = 0;       // the environment's sun
// 1: an environment lights the frame (frame.envSettings.x); 2: the same, by brute force (the
// reference the tests hold the prefiltered light against).
layout(constant_id = 8) const int ENVIRONMENT = 0;
int lightState(int i) { return i == 0 ? LIGHT0 : i == 1 ? LIGHT1 : i == 2 ? LIGHT2 : LIGHT3; }

layout(location = 0) in vec4 inWorldAndOcclusion;  // w: the vertex occlusion (scene/occlusion.h)
vec3 inWorld = inWorldAndOcclusion.xyz;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec2 inUv;
layout(location = 3) in float inViewDepth;
layout(location = 4) in vec4 inLightClip[RIG_LIGHTS];
layout(location = 7) in vec4 inLightClipN[RIG_LIGHTS];
layout(location = 10) in vec4 inTangent;  // a glTF file's TANGENT (object.textures.z), world space
#ifdef SUN_VARYINGS
// The sun's (gbuffer_vertex.glsl). The pipelines whose LIGHT3 is on are made of the _sun
// stages (gbuffer_pass.cpp), so the other ones never reach lightClip(SUN_LIGHT) below.
layout(location = 11) in vec4 inSunClip;
layout(location = 12) in vec4 inSunClipN;
#else
const vec4 inSunClip = vec4(0.0, 0.0, 0.0, 1.0), inSunClipN = vec4(0.0);
#endif
#ifdef ENVIRONMENT_VARYINGS
// The environment's irradiance at the vertex normal and its luminance's slope across it
// (gbuffer_vertex.glsl): environmentIrradiance below.
layout(location = 13) in vec3 inIrradiance;
layout(location = 14) in vec3 inIrradianceSlope;
#endif

// rgb diffuse; a: view-space distance along -Z signed by the matte (> 0 skin, < 0 other
// geometry, 0 background). One target instead of three: every SSS tap fetches colour and depth
// at once, and half floats keep 11 bits of depth (0.25 mm at half a metre, against a follow-
// surface fade over centimetres).
layout(location = 0) out vec4 outDiffuse;
layout(location = 1) out vec4 outSpecular;
#ifdef SIDE_B_DIFFUSE
// gbuffer_compare.frag: side B's diffuse (the same alpha), with B's transmittance
// (frame.transmit.zw: on, profile millimetres per metre), for an A/B comparison whose sides
// differ in nothing else the G-buffer reads.
layout(location = 2) out vec4 outDiffuseB;
#endif

// Light i's clip-space position of this point and of its normal direction (w = 0), from the
// vertex stage.
vec4 vertexLightClip(int i) { return i == SUN_LIGHT ? inSunClip : inLightClip[min(i, RIG_LIGHTS - 1)]; }
vec4 vertexLightClipN(int i) { return i == SUN_LIGHT ? inSunClipN : inLightClipN[min(i, RIG_LIGHTS - 1)]; }
// Light i's clip-space position of this point moved `offset` metres along the (geometric)
// normal; normalScale = +-1 / |inNormal|.
vec4 lightClip(int i, float offset, float normalScale) {
  return vertexLightClip(i) + (offset * normalScale) * vertexLightClipN(i);
}
vec3 shadowCoordOf(vec4 clip) {
  vec3 ndc = clip.xyz / clip.w;
  return vec3(ndc.xy * 0.5 + 0.5, ndc.z);
}

float linearShadowDepth(int i, float depth01) {
  float n = frame.lights[i].shadow.x, f = frame.lights[i].shadow.y;
  return n * f / (f - depth01 * (f - n));
}

// Four gathered values, (-,+) (+,+) (+,-) (-,-) around uv, weighed bilinearly.
float bilinearWeigh(vec4 c, vec2 uv, float texel) {
  vec2 f = fract(uv / texel - 0.5);
  return mix(mix(c.w, c.z, f.x), mix(c.x, c.y, f.x), f.y);
}
// A bilinearly filtered comparison from one gather of four comparisons (the depth format has
// no linear filtering on every device, so the shader weighs them itself).
float bilinearCompare(sampler2DShadow map, vec2 uv, float z, float texel) {
  return bilinearWeigh(textureGather(map, uv, z), uv, texel);
}

// Four filtered comparisons one texel apart: a 4x4-texel footprint weighted as a tent, which
// hides the map's texel steps where a 3x3 box showed them; refinement samples move it by
// sampleJitter (up to a texel each way), so a converged still averages a wider footprint.
// (The environment's sun, in a still: sunShadowAndPath below.)
float shadowVisibility(int i, sampler2DShadow map, float normalScale) {
  vec3 c = shadowCoordOf(lightClip(i, frame.lights[i].shadow.w, normalScale));
  if (any(lessThan(c.xy, vec2(0.0))) || any(greaterThan(c.xy, vec2(1.0))) || c.z >= 1.0) return 1.0;
  float texel = frame.lights[i].shadow.z;
  if (INTERACTIVE == 1) return bilinearCompare(map, c.xy, c.z, texel);
  float t = texel * frame.lights[i].color.w;
  c.xy += frame.sampleJitter.xy * texel;
  float sum = bilinearCompare(map, c.xy + vec2(-t, -t), c.z, texel) + bilinearCompare(map, c.xy + vec2(t, -t), c.z, texel) +
              bilinearCompare(map, c.xy + vec2(-t, t), c.z, texel) + bilinearCompare(map, c.xy + vec2(t, t), c.z, texel);
  return sum * 0.25;
}

// d'Eon's six Gaussians evaluated at distance d (profile millimetres) as Jimenez's
// transmittance does: exp(-d^2 / v) per term.
vec3 transmittanceProfile(float d) {
  float dd = -d * d;
  return vec3(0.233, 0.455, 0.649) * exp(dd / 0.0064) + vec3(0.100, 0.336, 0.344) * exp(dd / 0.0484) +
         vec3(0.118, 0.198, 0.000) * exp(dd / 0.187) + vec3(0.113, 0.007, 0.007) * exp(dd / 0.567) +
         vec3(0.358, 0.004, 0.000) * exp(dd / 1.99) + vec3(0.078, 0.000, 0.000) * exp(dd / 7.41);
}

// transmissionPath's result from four gathered shadow-map depths around the point and its view
// depth `here`. The mean of four texels (in the projection's depth, linearised once: over a few
// texels the difference is far below a millimetre): a single one aliased into stripes where the
// light grazes the head.
vec2 pathThrough(int i, vec4 d, float here, vec3 geomN, vec3 L) {
  float first = linearShadowDepth(i, 0.25 * (d.x + d.y + d.z + d.w));
  // Jimenez weighs by saturate(0.3 + N.-L); on this scan the 0.3 wrap lit a hard band along the
  // rim light's terminator, where the shadow map's thickness drops to zero, so the weight here
  // falls to zero at the terminator instead (squared: the chord there is short but the shadow
  // map cannot resolve it).
  float facing = clamp(dot(geomN, -L), 0.0, 1.0);
  return vec2(max(here - first, 0.0), facing * facing);
}

// Light that enters where the light hits the far side and leaves here: thickness is the
// distance, along the light's view, from the first surface the shadow map saw to this point
// (shrunk 1 mm inwards so that the surface itself reads as thin).
// Returns x: the thickness in metres, y: the weight of the light arriving (0 outside the map);
// `mmPerMetre` (frame.transmit.y, or .w for a comparison's side B) scales it to the profile.
vec2 transmissionPath(int i, sampler2D depthMap, float normalScale, vec3 geomN, vec3 L) {
  vec4 clip = lightClip(i, -0.001, normalScale);
  vec3 c = shadowCoordOf(clip);
  if (any(lessThan(c.xy, vec2(0.0))) || any(greaterThan(c.xy, vec2(1.0)))) return vec2(0.0);
  // clip.w: a perspective projection's w is the view depth
  return pathThrough(i, textureGather(depthMap, c.xy, 0), clip.w, geomN, L);
}
// The environment's sun in a still: its shadow and its transmission path from one gather of the
// raw depths, compared here as the comparison sampler would (LESS_OR_EQUAL), where the other
// lights take a comparison gather and a depth gather a millimetre apart along the normal (the
// two texel footprints are the same; about 3 % of the G-buffer under a sun map). One filtered
// comparison, moved across the penumbra's reach by each refinement sample: the converged still
// is as soft as the sun is large (the one light whose penumbra the still needs wide).
// Returns x: the visibility, yz: transmissionPath's thickness and weight.
vec3 sunShadowAndPath(sampler2D depthMap, float normalScale, vec3 geomN, vec3 L) {
  const int i = SUN_LIGHT;
  vec4 clip = lightClip(i, frame.lights[i].shadow.w, normalScale);
  vec3 c = shadowCoordOf(clip);
  if (any(lessThan(c.xy, vec2(0.0))) || any(greaterThan(c.xy, vec2(1.0)))) return vec3(1.0, 0.0, 0.0);
  float texel = frame.lights[i].shadow.z;
  vec2 uv = c.xy + frame.sampleJitter.xy * max(texel * frame.lights[i].color.w, texel);
  vec4 d = textureGather(depthMap, uv, 0);
  float visibility = c.z >= 1.0 ? 1.0 : bilinearWeigh(vec4(lessThanEqual(vec4(c.z), d)), uv, texel);
  // The view depth 1 mm inside, where transmissionPath measures: w is linear in the offset.
  float inward = (frame.lights[i].shadow.w + 0.001) * normalScale;
  float here = clip.w - inward * vertexLightClipN(i).w;
  return vec3(visibility, pathThrough(i, d, here, geomN, L));
}
vec3 transmitted(vec2 path, float mmPerMetre) {
  if (path.y == 0.0) return vec3(0.0);
  return transmittanceProfile(path.x * mmPerMetre) * path.y;
}

// Per-pixel tangent frame from screen-space derivatives (Schüler's cotangent frame, as three.js
// does for meshes without tangents). The scan's UV islands split vertices, and per-vertex
// tangents interpolated across those seams showed as bands; the derivative frame has no seams.
// The sign of the screen basis' orientation makes it independent of Vulkan's y-down origin.
mat3 cotangentFrame(vec3 N, vec3 p, vec2 uv) {
  vec3 dp1 = dFdx(p), dp2 = dFdy(p);
  vec2 duv1 = dFdx(uv), duv2 = dFdy(uv);
  vec3 dp2perp = cross(dp2, N), dp1perp = cross(N, dp1);
  vec3 T = dp2perp * duv1.x + dp1perp * duv2.x;
  vec3 B = dp2perp * duv1.y + dp1perp * duv2.y;
  float orientation = dot(cross(dp1, dp2), N) < 0.0 ? -1.0 : 1.0;
  float invMax = inversesqrt(max(max(dot(T, T), dot(B, B)), 1e-20));
  return mat3(T * (invMax * orientation), B * (invMax * orientation), N);
}

// `diffuseB`: side B's diffuse (SIDE_B_DIFFUSE), summed in the same order as `diffuse` so that
// it is bit for bit what B's own G-buffer would hold.
// `ownRoughness`, `metallic`: a non-skin glTF material's (ownRoughness < 0: the skin's).
void shadeLight(int i, sampler2DShadow compareMap, sampler2D depthMap, bool skin, vec3 N, vec3 geomN,
                float normalScale, vec3 V, vec3 albedo, float ownRoughness, float metallic, inout vec3 diffuse,
                inout vec3 diffuseB, inout vec3 specular) {
  if (lightState(i) == 0) return;
  vec3 L = normalize(frame.lights[i].position.xyz - inWorld);
  vec3 light = frame.lights[i].color.rgb;
  bool shadowed = lightState(i) == 2;
  const bool sunStill = i == SUN_LIGHT && INTERACTIVE == 0;
  vec3 sun = sunStill && shadowed ? sunShadowAndPath(depthMap, normalScale, geomN, L) : vec3(1.0, 0.0, 0.0);
  float visibility = sunStill ? sun.x : shadowed ? shadowVisibility(i, compareMap, normalScale) : 1.0;
  vec3 lambert = albedo * light * (max(dot(N, L), 0.0) * visibility);
  diffuse += lambert;
#ifdef SIDE_B_DIFFUSE
  diffuseB += lambert;
  bool anyTransmit = frame.transmit.x > 0.5 || frame.transmit.z > 0.5;
#else
  bool anyTransmit = frame.transmit.x > 0.5;
#endif
  if (TRANSMIT == 1 && skin && shadowed && anyTransmit) {
    vec2 path = sunStill ? sun.yz : transmissionPath(i, depthMap, normalScale, geomN, L);
    if (frame.transmit.x > 0.5) diffuse += albedo * light * transmitted(path, frame.transmit.y);
#ifdef SIDE_B_DIFFUSE
    if (frame.transmit.z > 0.5) diffuseB += albedo * light * transmitted(path, frame.transmit.w);
#endif
  }
  // A non-skin glTF material (surface.y >= 0): GGX with its own roughness, f0 0.04 for a
  // dielectric rising to 1 for a metal (its colour is applied to the sum in main).
  float spec;
  if (kOwnBrdf) {
    spec = specularGgx(N, V, L, ownRoughness, mix(0.04, 1.0, metallic));
  } else {
    float roughness = frame.skin.x, f0 = frame.skin.z;
    spec = SKIN_BRDF == 2   ? specularKelemen(N, V, L, roughness, f0)
           : SKIN_BRDF == 1 ? specularGgx(N, V, L, roughness, f0)
                            : specularBlinnPhong(N, V, L, roughness, f0);
  }
  specular += light * (spec * visibility * frame.lights[i].position.w);
}

// The environment's light on this surface: diffuse from the irradiance cube, specular by the
// split sum (Karis 2013) with a multiple-scattering energy compensation, 1 + f0 (1 / (A + B) - 1)
// (Turquin 2019, as Filament does: single-scatter GGX loses energy as roughness grows), each
// darkened by the model's occlusion when it is on (specular occlusion after Lagarde and
// de Rousiers 2014).
// The reference: the diffuse and specular integrals over the map itself, by 4096 cosine-
// distributed and 4096 GGX-distributed samples (Hammersley, turned per pixel), with the same
// BRDF and compensation as the split sum above; no occlusion. Seconds a frame: for tests only.
const int kReferenceSamples = 4096;
vec3 mapRadiance(vec3 d) {
  d = toEnvironment(d);
  return textureLod(envMap, vec2(atan(d.z, d.x) / (2.0 * PI) + 0.5, 0.5 - asin(clamp(d.y, -1.0, 1.0)) / PI), 0.0).rgb;
}
float radicalInverse(uint bits) {
  bits = (bits << 16u) | (bits >> 16u);
  bits = ((bits & 0x55555555u) << 1u) | ((bits & 0xAAAAAAAAu) >> 1u);
  bits = ((bits & 0x33333333u) << 2u) | ((bits & 0xCCCCCCCCu) >> 2u);
  bits = ((bits & 0x0F0F0F0Fu) << 4u) | ((bits & 0xF0F0F0F0u) >> 4u);
  bits = ((bits & 0x00FF00FFu) << 8u) | ((bits & 0xFF00FF00u) >> 8u);
  return float(bits) * 2.3283064365386963e-10;
}
mat3 frameAround(vec3 n) {
  vec3 up = abs(n.z) < 0.999 ? vec3(0.0, 0.0, 1.0) : vec3(1.0, 0.0, 0.0);
  vec3 t = normalize(cross(up, n));
  return mat3(t, cross(n, t), n);
}
void referenceEnvironment(vec3 N, vec3 V, vec3 albedo, float roughness, float f0, inout vec3 diffuse,
                          inout vec3 specular) {
  mat3 basis = frameAround(N);
  float turn = fract(sin(dot(gl_FragCoord.xy, vec2(12.9898, 78.233))) * 43758.5453);
  vec3 irradiance = vec3(0.0), reflected = vec3(0.0);
  float alpha = roughness * roughness, k = alpha * 0.5, nDotV = max(dot(N, V), 1e-4);
  for (int i = 0; i < kReferenceSamples; ++i) {
    float u = (float(i) + 0.5) / float(kReferenceSamples), phi = 2.0 * PI * fract(radicalInverse(uint(i)) + turn);
    // Cosine-distributed: the radiance's mean is E / pi.
    float r = sqrt(u);
    irradiance += mapRadiance(basis * vec3(r * cos(phi), r * sin(phi), sqrt(1.0 - u)));
    // GGX-distributed half vectors: weight F G v.h / (n.h n.v).
    float cosTheta = sqrt((1.0 - u) / (1.0 + (alpha * alpha - 1.0) * u)), sinTheta = sqrt(1.0 - cosTheta * cosTheta);
    vec3 H = basis * vec3(sinTheta * cos(phi), sinTheta * sin(phi), cosTheta);
    vec3 L = 2.0 * dot(V, H) * H - V;
    float nDotL = dot(N, L), nDotH = max(dot(N, H), 1e-4), vDotH = max(dot(V, H), 0.0);
    if (nDotL <= 0.0) continue;
    float g = (nDotL / (nDotL * (1.0 - k) + k)) * (nDotV / (nDotV * (1.0 - k) + k));
    reflected += mapRadiance(L) * (fresnelSchlick(f0, vDotH) * g * vDotH / (nDotH * nDotV));
  }
  float intensity = frame.envRotation.w;
  diffuse += albedo * irradiance * (intensity / float(kReferenceSamples));
  vec2 dfg = texture(envDfg, vec2(nDotV, roughness)).rg;
  float compensation = 1.0 + f0 * (1.0 / max(dfg.x + dfg.y, 1e-3) - 1.0);
  specular += reflected * (intensity * compensation / float(kReferenceSamples));
}

// E(N) / pi at the shading normal N. On skin, in the environment's stages: the irradiance at the
// vertex normal, read by the vertex stage, changed by its slope over the normal map's tilt
// N - geomN (first order: within a few percent of the cube at N for tilts up to 15 degrees,
// environment_test.cpp); the skin's SSS blurs its diffuse anyway. The cube read per pixel cost
// about 3 % of a frame under an environment (docs/environment.md). Back faces (inside the
// scan's open neck) take their front's light, as they take its baked occlusion. Other
// materials keep the read at N: they have no blur to hide a coarse mesh's interpolation.
vec3 environmentIrradiance(vec3 N, vec3 geomN) {
#ifdef ENVIRONMENT_VARYINGS
  if (kSkin) return inIrradiance * max(1.0 + dot(inIrradianceSlope, N - geomN), 0.0);
#endif
  return texture(envIrradiance, toEnvironment(N)).rgb;
}

void shadeEnvironment(vec3 N, vec3 geomN, vec3 V, vec3 albedo, float roughness, float f0, float occlusion, inout vec3 diffuse,
                      inout vec3 specular) {
  if (ENVIRONMENT == 2) {
    referenceEnvironment(N, V, albedo, roughness, f0, diffuse, specular);
    return;
  }
  float intensity = frame.envRotation.w;
  float ao = frame.envSettings.y > 0.5 ? occlusion : 1.0;
  diffuse += albedo * environmentIrradiance(N, geomN) * (intensity * ao);
  float nDotV = max(dot(N, V), 1e-4);
  // The lobe's dominant direction leans from the mirror direction towards the normal as the
  // surface roughens (Lagarde and de Rousiers 2014; Filament's lerp by alpha): the prefilter
  // assumed V = N, and this recovers most of what that costs at grazing angles.
  float alpha = roughness * roughness;
  vec3 R = normalize(mix(reflect(-V, N), N, alpha));
  vec3 prefiltered = textureLod(envSpecular, toEnvironment(R), roughness * frame.envRotation.z).rgb * intensity;
  vec2 dfg = texture(envDfg, vec2(nDotV, roughness)).rg;
  float singleScatter = dfg.x + dfg.y;
  float energy = (f0 * dfg.x + dfg.y) * (1.0 + f0 * (1.0 / max(singleScatter, 1e-3) - 1.0));
  float specularOcclusion =
      frame.envSettings.y > 0.5 ? clamp(pow(nDotV + ao, exp2(-16.0 * roughness - 1.0)) - 1.0 + ao, 0.0, 1.0) : 1.0;
  specular += prefiltered * (energy * specularOcclusion);
}

void main() {
  float normalScale = (gl_FrontFacing ? 1.0 : -1.0) * inversesqrt(dot(inNormal, inNormal));
  vec3 geomN = inNormal * normalScale;  // flipped on back faces: the head scan is open at the neck
  bool skin = kSkin;
  bool normalMap = kNormalMap && frame.maps.x > 0.0;
  bool specularMap = kSpecularMap && frame.maps.y > 0.5;
  vec3 N = geomN;
  // Normal (rgb) and specular (a) maps in one fetch; uniform control flow (per draw / frame).
  vec4 maps = normalMap || specularMap ? texture(normalTex, inUv) : vec4(0.5, 0.5, 1.0, 1.0);
  if (normalMap) {
    mat3 tbn;
    if (kFileTangents) {
      // The file's tangents (glTF: B = cross(N, T) * w), Gram-Schmidt against the shading normal.
      vec3 T = normalize(inTangent.xyz - geomN * dot(geomN, inTangent.xyz));
      tbn = mat3(T, cross(geomN, T) * inTangent.w, geomN);
    } else {
      tbn = cotangentFrame(geomN, inWorld, inUv);
    }
    vec3 n = maps.xyz * 2.0 - 1.0;
    n.xy *= frame.maps.x * object.surface.x;  // the session's strength times the material's scale
    N = normalize(tbn * vec3(n.xy, max(n.z, 1e-3)));
  }
  vec3 V = normalize(frame.cameraPos.xyz - inWorld);

  vec3 tint = skin ? frame.skinTint.rgb : vec3(1.0);
  vec4 base = texture(albedoTex, inUv) * object.color;
  float metallic = object.surface.w;
  float ownRoughness = object.surface.y;
  if (kMetalRoughMap && kOwnBrdf) {
    vec4 mr = texture(metalRoughTex, inUv);
    ownRoughness = max(ownRoughness * mr.g, 0.02);
    metallic *= mr.b;
  }
  vec3 albedo = base.rgb * tint * (1.0 - metallic);
  // Non-skin glTF materials: specular at full intensity, coloured by the base colour as metal.
  bool ownSpecular = kOwnBrdf;
  float specularScale = ownSpecular ? 1.0 : frame.skin.w;
  vec3 specularTint = ownSpecular ? mix(vec3(1.0), base.rgb, metallic) : vec3(1.0);
  float ambientOcclusion = 1.0;
  // glTF occlusion: ambient light only, as the spec says (1 + strength * (texel - 1)).
  if (kOcclusionMap) ambientOcclusion = 1.0 + object.textures.x * (texture(occlusionTex, inUv).r - 1.0);
  // What the environment's light is occluded by: the material's own map and the model's baked
  // per-vertex occlusion of the sky (scene/occlusion.h); not the head's specular map, whose
  // blotches over the stubble showed once the environment was most of the light.
  float environmentOcclusion = ambientOcclusion * inWorldAndOcclusion.w;
  if (specularMap) {
    // One grey channel: normalised to mean 1 it redistributes specular over the face; where it
    // is dark (creases, eyelids) it also occludes some of the ambient light.
    float s = maps.a * frame.maps.z;
    specularScale *= s;
    ambientOcclusion = clamp(s, 0.35, 1.0);
  }

  // An environment replaces the rig's ambient term with its own light.
  vec3 diffuse = ENVIRONMENT != 0 ? vec3(0.0) : albedo * frame.ambient.rgb * ambientOcclusion;
  vec3 specular = vec3(0.0);
  if (ENVIRONMENT != 0) {
    float roughness = kOwnBrdf ? ownRoughness : frame.skin.x;
    float f0 = kOwnBrdf ? mix(0.04, 1.0, metallic) : frame.skin.z;
    shadeEnvironment(N, geomN, V, albedo, roughness, f0, environmentOcclusion, diffuse, specular);
  }
  vec3 diffuseB = diffuse;
  shadeLight(0, shadowCompare0, shadowDepth0, skin, N, geomN, normalScale, V, albedo, ownRoughness, metallic, diffuse, diffuseB, specular);
  shadeLight(1, shadowCompare1, shadowDepth1, skin, N, geomN, normalScale, V, albedo, ownRoughness, metallic, diffuse, diffuseB, specular);
  shadeLight(2, shadowCompare2, shadowDepth2, skin, N, geomN, normalScale, V, albedo, ownRoughness, metallic, diffuse, diffuseB, specular);
  shadeLight(3, shadowCompare3, shadowDepth3, skin, N, geomN, normalScale, V, albedo, ownRoughness, metallic, diffuse, diffuseB, specular);

  // alphaMode MASK (and BLEND, drawn as MASK): the depth pre-pass cut the same texels out
  // (gbuffer_mask.frag), so what lies behind is the front-most surface here.
  if (object.surface.z > 0.0 && base.a < object.surface.z) discard;
  float signedDepth = object.material.x > 0.5 ? inViewDepth : -inViewDepth;
  outDiffuse = vec4(diffuse, signedDepth);
#ifdef SIDE_B_DIFFUSE
  outDiffuseB = vec4(diffuseB, signedDepth);
#endif
  outSpecular = vec4(specular * specularScale * specularTint, 1.0);
}
