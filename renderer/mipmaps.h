// Mip chains for sRGB textures, built on the CPU at load time: each level averages 2x2 texels
// in linear light (averaging sRGB-encoded bytes would darken edges) and re-encodes to sRGB.
#pragma once

#include <cstdint>
#include <vector>

#include "scene/mesh.h"

namespace sss {

// Level 0 is the image itself; the last level is 1x1.
std::vector<std::vector<uint8_t>> buildSrgbMipChain(const ImageData& image);
// The same for data textures (normal and specular maps): plain averages of the stored values.
std::vector<std::vector<uint8_t>> buildLinearMipChain(const ImageData& image);

}  // namespace sss
