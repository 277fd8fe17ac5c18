#version 450
// G-buffer pass of an A/B comparison whose sides differ only in transmittance (SSS on/off,
// its width or translucency): gbuffer.frag plus side B's diffuse as a third output, so that
// one G-buffer serves both sides (renderer/passes/compare_pass.h).
#extension GL_GOOGLE_include_directive : require
#define SIDE_B_DIFFUSE
#include "gbuffer_shading.glsl"
