// Specular BRDFs: normalised Blinn-Phong and GGX (Trowbridge-Reitz D, Schlick F, Smith-Schlick
// G) from the seed, and Kelemen / Szirmay-Kalos with a Beckmann distribution (the skin model of
// d'Eon & Luebke and of Jimenez's demo). Each returns reflected radiance per unit incoming
// radiance, N.L included.
#ifndef SSS_BRDF_GLSL
#define SSS_BRDF_GLSL

#include "common.glsl"

float fresnelSchlick(float f0, float vDotH) {
  return f0 + (1.0 - f0) * pow(1.0 - vDotH, 5.0);
}

// Blinn-Phong with the exponent that matches a Beckmann lobe of the same roughness
// (n = 2/a^2 - 2, a = roughness^2) and energy normalisation (n + 8) / (8 pi). No Fresnel: the
// seed keeps it as the "classic empirical" model.
float specularBlinnPhong(vec3 N, vec3 V, vec3 L, float roughness, float f0) {
  vec3 H = normalize(V + L);
  float a = roughness * roughness;
  float n = max(2.0 / (a * a) - 2.0, 1.0);
  float nDotL = max(dot(N, L), 0.0);
  return f0 * (n + 8.0) / (8.0 * PI) * pow(max(dot(N, H), 0.0), n) * nDotL;
}

float specularGgx(vec3 N, vec3 V, vec3 L, float roughness, float f0) {
  vec3 H = normalize(V + L);
  float nDotL = max(dot(N, L), 0.0);
  float nDotV = max(dot(N, V), 1e-4);
  float nDotH = max(dot(N, H), 0.0);
  float a = roughness * roughness;
  float a2 = a * a;
  float d = nDotH * nDotH * (a2 - 1.0) + 1.0;
  float D = a2 / (PI * d * d);
  float F = fresnelSchlick(f0, max(dot(V, H), 0.0));
  float k = (roughness + 1.0) * (roughness + 1.0) / 8.0;  // Schlick-GGX for direct light
  float G = (nDotL / (nDotL * (1.0 - k) + k)) * (nDotV / (nDotV * (1.0 - k) + k));
  return D * F * G / (4.0 * nDotV);  // = D F G / (4 N.L N.V) * N.L
}

// Kelemen / Szirmay-Kalos: Beckmann P_H (evaluated directly rather than from the reference's
// lookup texture) times Fresnel over |L + V|^2 with the unnormalised half vector. Fresnel is
// the reference demo's lerp(0.25, Schlick, 0.82), which keeps a floor of reflectance at normal
// incidence; the roughness is Beckmann's m.
float specularKelemen(vec3 N, vec3 V, vec3 L, float m, float f0) {
  float nDotL = dot(N, L);
  if (nDotL <= 0.0) return 0.0;
  vec3 h = L + V;
  vec3 H = normalize(h);
  float nDotH = max(dot(N, H), 1e-4);
  float c2 = nDotH * nDotH;
  float tan2 = (1.0 - c2) / c2;
  float m2 = m * m;
  float ph = exp(-tan2 / m2) / (m2 * c2 * c2);
  float F = mix(0.25, fresnelSchlick(f0, max(dot(H, V), 0.0)), 0.82);
  return nDotL * max(ph * F / dot(h, h), 0.0);
}

#endif
