// Shared helpers: constants, colour-space conversion and tone mapping.
#ifndef SSS_COMMON_GLSL
#define SSS_COMMON_GLSL

const float PI = 3.14159265358979;

float luminance(vec3 c) { return dot(c, vec3(0.2126, 0.7152, 0.0722)); }

// Linear -> sRGB transfer function (IEC 61966-2-1), per channel.
vec3 srgbEncode(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  vec3 lo = c * 12.92;
  vec3 hi = 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055;
  return mix(lo, hi, step(vec3(0.0031308), c));
}

// Reinhard (per channel): maps [0, inf) to [0, 1).
vec3 tonemapReinhard(vec3 c) { return c / (1.0 + c); }

#endif
