#version 450
// gbuffer_compare.frag lit by an environment with its sun (gbuffer_sun.frag).
#extension GL_GOOGLE_include_directive : require
#define SIDE_B_DIFFUSE
#define ENVIRONMENT_VARYINGS
#define SUN_VARYINGS
#include "gbuffer_shading.glsl"
