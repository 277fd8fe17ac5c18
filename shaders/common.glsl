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

// sRGB -> linear (the inverse of srgbEncode), per channel.
vec3 srgbDecode(vec3 c) {
  vec3 lo = c / 12.92;
  vec3 hi = pow((c + 0.055) / 1.055, vec3(2.4));
  return mix(lo, hi, step(vec3(0.04045), c));
}

// Reinhard (per channel): maps [0, inf) to [0, 1).
vec3 tonemapReinhard(vec3 c) { return c / (1.0 + c); }

// Hable's filmic curve (Uncharted 2) with the reference demo's constants, white point 11.2.
vec3 hableCurve(vec3 x) {
  const float A = 0.15, B = 0.50, C = 0.10, D = 0.20, E = 0.02, F = 0.30;
  return ((x * (A * x + C * B) + D * E) / (x * (A * x + B) + D * F)) - E / F;
}
vec3 tonemapFilmic(vec3 c) { return hableCurve(c) / hableCurve(vec3(11.2)); }

#endif
