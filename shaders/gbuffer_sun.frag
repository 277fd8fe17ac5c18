#version 450
// G-buffer pass, fragment stage, lit by an environment with its sun: gbuffer_environment.frag
// with the sun's clip coordinates from the vertex stage too (gbuffer_sun.vert).
#extension GL_GOOGLE_include_directive : require
#define ENVIRONMENT_VARYINGS
#define SUN_VARYINGS
#include "gbuffer_shading.glsl"
