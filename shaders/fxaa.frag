#version 450
// Single-frame anti-aliasing: FXAA 3.11 (Timothy Lottes, NVIDIA 2011), its "quality" variant
// (FxaaPixelShader with FXAA_PC 1), preset 12 (its default: 5 search steps). It reads the composite's
// copy (`ldr`: tone-mapped sRGB-encoded colour, perceptual luma in alpha, RGBA8, written by
// composite.frag as a second attachment) and writes the final image; the pass runs
// only inside the geometry's screen rectangle (fxaa_pass.cpp), outside it the composite's own
// output stays. Luma is taken from the sRGB-encoded values, as FXAA expects (edges are judged
// as they are seen). One change from FXAA 3.11: its final bilinear tap blends sRGB-encoded values;
// here the same two pixels are blended in linear light (+2.6 dB in sss-converge's edge band,
// docs/convergence.md).
//
// The algorithm, per pixel: (1) early exit where the local luma range of the 4-neighbourhood
// is below max(edgeThresholdMin, edgeThreshold * the brightest); (2) the edge's orientation from
// the 3x3 neighbourhood's second differences; (3) from the half-pixel between this pixel and its
// steeper neighbour, search along the edge in both directions until the luma leaves the pair's
// mean by a quarter of the gradient: the two ends give the pixel's position on the stair step
// and so how far to shift the sample across the edge; (4) a sub-pixel term from the 3x3 low-pass
// (thin features and single-pixel speckles) when it shifts more.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(set = 0, binding = 0) uniform sampler2D ldr;  // RGBA16F, bilinear, clamped

layout(push_constant, std140) uniform Push {
  vec2 rcpFrame;            // 1 / the frame's size in pixels
  float subpix;             // FXAA's fxaaQualitySubpix: amount of sub-pixel aliasing removal
  float edgeThreshold;      // fxaaQualityEdgeThreshold: minimum local contrast, relative
  float edgeThresholdMin;   // fxaaQualityEdgeThresholdMin: minimum local contrast, absolute
} pc;

layout(location = 0) in vec2 inUv;
layout(location = 0) out vec4 outColor;

// FXAA_QUALITY__PRESET 12: the search's step lengths in pixels, P0..P4. (Preset 39's 12 steps
// cost three times as much on lavapipe for the same edge-band PSNR within 0.1 dB.)
const int kSteps = 5;
const float kStep[kSteps] = float[](1.0, 1.5, 2.0, 4.0, 12.0);

float lumaAt(vec2 uv) { return textureLod(ldr, uv, 0.0).a; }
// The 3x3 neighbourhood lands on texel centres: exact fetches, cheaper than filtered taps on
// lavapipe, clamped to the frame as the sampler would be.
vec4 fetch(ivec2 p) { return texelFetch(ldr, clamp(p, ivec2(0), textureSize(ldr, 0) - 1), 0); }
float lumaOff(ivec2 p, ivec2 o) { return fetch(p + o).a; }

void main() {
  // Texel centres: the pixel's own colour exactly (bilinear taps at centres are exact).
  vec2 posM = (floor(gl_FragCoord.xy) + 0.5) * pc.rcpFrame;
  ivec2 px = ivec2(gl_FragCoord.xy);
  vec4 rgbyM = texelFetch(ldr, px, 0);
  float lumaM = rgbyM.a;
  float lumaS = lumaOff(px, ivec2(0, 1));
  float lumaE = lumaOff(px, ivec2(1, 0));
  float lumaN = lumaOff(px, ivec2(0, -1));
  float lumaW = lumaOff(px, ivec2(-1, 0));

  float rangeMax = max(max(lumaN, lumaW), max(lumaE, max(lumaS, lumaM)));
  float rangeMin = min(min(lumaN, lumaW), min(lumaE, min(lumaS, lumaM)));
  float range = rangeMax - rangeMin;
  // No edge: the output keeps the composite's own pixel (the copy here is RGBA16F, whose
  // rounding could move an 8-bit code), and the write is saved.
  if (range < max(pc.edgeThresholdMin, rangeMax * pc.edgeThreshold)) discard;

  float lumaNW = lumaOff(px, ivec2(-1, -1));
  float lumaSE = lumaOff(px, ivec2(1, 1));
  float lumaNE = lumaOff(px, ivec2(1, -1));
  float lumaSW = lumaOff(px, ivec2(-1, 1));

  // Orientation: second differences across each direction, the centre row weighted twice.
  float lumaNS = lumaN + lumaS;
  float lumaWE = lumaW + lumaE;
  float lumaNESE = lumaNE + lumaSE;
  float lumaNWNE = lumaNW + lumaNE;
  float lumaNWSW = lumaNW + lumaSW;
  float lumaSWSE = lumaSW + lumaSE;
  float edgeHorz = abs(-2.0 * lumaW + lumaNWSW) + 2.0 * abs(-2.0 * lumaM + lumaNS) + abs(-2.0 * lumaE + lumaNESE);
  float edgeVert = abs(-2.0 * lumaS + lumaSWSE) + 2.0 * abs(-2.0 * lumaM + lumaWE) + abs(-2.0 * lumaN + lumaNWNE);
  bool horzSpan = edgeHorz >= edgeVert;

  // Sub-pixel term: how far the pixel is from its 3x3 low-pass, relative to the local range.
  float subpixA = 2.0 * (lumaNS + lumaWE) + (lumaNWSW + lumaNESE);
  float subpixB = subpixA * (1.0 / 12.0) - lumaM;
  float subpixC = clamp(abs(subpixB) / range, 0.0, 1.0);
  float subpixD = -2.0 * subpixC + 3.0;
  float subpixF = subpixD * subpixC * subpixC;
  float subpixH = subpixF * subpixF * pc.subpix;

  // The neighbour pair across the edge, and the steeper side.
  float lengthSign = horzSpan ? pc.rcpFrame.y : pc.rcpFrame.x;
  if (!horzSpan) {
    lumaN = lumaW;
    lumaS = lumaE;
  }
  float gradientN = lumaN - lumaM;
  float gradientS = lumaS - lumaM;
  bool pairN = abs(gradientN) >= abs(gradientS);
  float gradient = max(abs(gradientN), abs(gradientS));
  if (pairN) lengthSign = -lengthSign;
  float lumaNN = (pairN ? lumaN : lumaS) + lumaM;  // twice the pair's mean

  // Search along the edge from the half-pixel between the pair.
  vec2 posB = posM;
  vec2 offNP = horzSpan ? vec2(pc.rcpFrame.x, 0.0) : vec2(0.0, pc.rcpFrame.y);
  if (horzSpan) posB.y += lengthSign * 0.5;
  else posB.x += lengthSign * 0.5;
  float gradientScaled = gradient * 0.25;
  bool lumaMLTZero = lumaM - lumaNN * 0.5 < 0.0;

  vec2 posN = posB - offNP * kStep[0];
  vec2 posP = posB + offNP * kStep[0];
  float lumaEndN = lumaAt(posN) - lumaNN * 0.5;
  float lumaEndP = lumaAt(posP) - lumaNN * 0.5;
  bool doneN = abs(lumaEndN) >= gradientScaled;
  bool doneP = abs(lumaEndP) >= gradientScaled;
  for (int i = 1; i < kSteps && !(doneN && doneP); ++i) {
    if (!doneN) {
      posN -= offNP * kStep[i];
      lumaEndN = lumaAt(posN) - lumaNN * 0.5;
      doneN = abs(lumaEndN) >= gradientScaled;
    }
    if (!doneP) {
      posP += offNP * kStep[i];
      lumaEndP = lumaAt(posP) - lumaNN * 0.5;
      doneP = abs(lumaEndP) >= gradientScaled;
    }
  }

  // The nearer end decides: the pixel shifts across the edge by its distance from that end
  // relative to the span's length (0.5 at the end of a step, 0 at its middle), but only if the
  // luma there moves the way this pixel's does (else the end belongs to another edge).
  float dstN = horzSpan ? posM.x - posN.x : posM.y - posN.y;
  float dstP = horzSpan ? posP.x - posM.x : posP.y - posM.y;
  bool directionN = dstN < dstP;
  float dst = min(dstN, dstP);
  bool goodSpan = directionN ? ((lumaEndN < 0.0) != lumaMLTZero) : ((lumaEndP < 0.0) != lumaMLTZero);
  float pixelOffset = -dst / (dstN + dstP) + 0.5;
  float offset = max(goodSpan ? pixelOffset : 0.0, subpixH);
  // FXAA 3.11 takes one bilinear tap at the shifted position, which blends the sRGB-encoded
  // values; here the same blend of this pixel and its neighbour across the edge is taken in
  // linear light, as the display (and a supersampled render's box filter) mixes them: an
  // encoded blend darkens a bright edge against the dark background.
  vec2 across = horzSpan ? vec2(0.0, lengthSign) : vec2(lengthSign, 0.0);
  vec3 neighbour = fetch(px + ivec2(sign(across))).rgb;
  outColor = vec4(srgbEncode(mix(srgbDecode(rgbyM.rgb), srgbDecode(neighbour), offset)), 1.0);
}
