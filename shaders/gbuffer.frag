#version 450
// G-buffer pass, fragment stage: diffuse (with depth and matte in alpha) and specular.
// The shading is in gbuffer_shading.glsl, shared with gbuffer_compare.frag.
#extension GL_GOOGLE_include_directive : require
#include "gbuffer_shading.glsl"
