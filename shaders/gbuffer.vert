#version 450
// G-buffer pass, vertex stage, for the pipelines without an environment's sun, and the depth
// pre-passes (gbuffer_vertex.glsl).
#extension GL_GOOGLE_include_directive : require
#include "gbuffer_vertex.glsl"
