#version 450
// gbuffer_compare.frag lit by an environment without a sun (gbuffer_environment.frag).
#extension GL_GOOGLE_include_directive : require
#define SIDE_B_DIFFUSE
#define ENVIRONMENT_VARYINGS
#include "gbuffer_shading.glsl"
