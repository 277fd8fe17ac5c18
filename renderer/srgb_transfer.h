// The sRGB transfer function (IEC 61966-2-1) on 8-bit codes, for averaging in linear light on
// the CPU: the textures' mip chains (mipmaps.cpp) and sss-converge's supersampled reference.
#pragma once

#include <array>
#include <cstdint>

namespace sss {

// Linear [0, 1] of every code.
const std::array<float, 256>& srgbDecodeTable();
inline float srgbToLinear(uint8_t code) { return srgbDecodeTable()[code]; }
// Clamped to [0, 1] and rounded to the nearest code.
uint8_t linearToSrgb(float linear);

}  // namespace sss
