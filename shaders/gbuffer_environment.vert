#version 450
// G-buffer pass, vertex stage, for the pipelines lit by an environment without a sun: the
// irradiance at the vertex normal too (gbuffer_vertex.glsl).
#extension GL_GOOGLE_include_directive : require
#define ENVIRONMENT_VARYINGS
#include "gbuffer_vertex.glsl"
