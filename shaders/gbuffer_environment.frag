#version 450
// G-buffer pass, fragment stage, lit by an environment without a sun: gbuffer.frag with the
// irradiance at the vertex normal from the vertex stage (gbuffer_environment.vert).
#extension GL_GOOGLE_include_directive : require
#define ENVIRONMENT_VARYINGS
#include "gbuffer_shading.glsl"
