#version 450
// G-buffer pass, fragment stage, lit by an environment's sun: gbuffer.frag with the sun's clip
// coordinates from the vertex stage (gbuffer_sun.vert).
#extension GL_GOOGLE_include_directive : require
#define SUN_VARYINGS
#include "gbuffer_shading.glsl"
