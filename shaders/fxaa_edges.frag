#version 450
// FXAA's first step on its own (fxaa.frag: the luma range of the 4-neighbourhood against the
// thresholds), marking the pixels FXAA would change in a depth mask (fxaa_pass.cpp): the pixels
// it keeps are discarded here, the others get depth 0. The FXAA pass then tests against the
// mask early, so that llvmpipe skips the 4x4 blocks without an edge (a discard in FXAA itself
// still runs the whole shader on them). The same arithmetic as fxaa.frag's early exit, so the
// mask holds exactly the pixels FXAA writes.
#extension GL_GOOGLE_include_directive : require

layout(set = 0, binding = 0) uniform sampler2D ldr;

layout(push_constant, std140) uniform Push {
  vec2 rcpFrame;
  float subpix;
  float edgeThreshold;
  float edgeThresholdMin;
} pc;

layout(location = 0) in vec2 inUv;

vec4 fetch(ivec2 p) { return texelFetch(ldr, clamp(p, ivec2(0), textureSize(ldr, 0) - 1), 0); }
float lumaOff(ivec2 p, ivec2 o) { return fetch(p + o).a; }

void main() {
  ivec2 px = ivec2(gl_FragCoord.xy);
  float lumaM = texelFetch(ldr, px, 0).a;
  float lumaS = lumaOff(px, ivec2(0, 1));
  float lumaE = lumaOff(px, ivec2(1, 0));
  float lumaN = lumaOff(px, ivec2(0, -1));
  float lumaW = lumaOff(px, ivec2(-1, 0));
  float rangeMax = max(max(lumaN, lumaW), max(lumaE, max(lumaS, lumaM)));
  float rangeMin = min(min(lumaN, lumaW), min(lumaE, min(lumaS, lumaM)));
  float range = rangeMax - rangeMin;
  if (range < max(pc.edgeThresholdMin, rangeMax * pc.edgeThreshold)) discard;
}
