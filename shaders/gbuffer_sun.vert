#version 450
// G-buffer pass, vertex stage, for the pipelines lit by an environment with its sun:
// gbuffer_environment.vert with the sun's clip coordinates too (gbuffer_vertex.glsl).
#extension GL_GOOGLE_include_directive : require
#define ENVIRONMENT_VARYINGS
#define SUN_VARYINGS
#include "gbuffer_vertex.glsl"
