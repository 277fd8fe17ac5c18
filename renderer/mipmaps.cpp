// sRGB-correct mip chains (see mipmaps.h).
#include "mipmaps.h"

#include "srgb_transfer.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace sss {
namespace {

template <typename Average>
std::vector<std::vector<uint8_t>> buildMipChain(const ImageData& image, Average average) {
  std::vector<std::vector<uint8_t>> levels{image.rgba};
  uint32_t w = image.width, h = image.height;
  while (w > 1 || h > 1) {
    uint32_t nw = std::max(1u, w / 2), nh = std::max(1u, h / 2);
    const auto& src = levels.back();
    std::vector<uint8_t> dst(size_t(nw) * nh * 4);
    for (uint32_t y = 0; y < nh; ++y)
      for (uint32_t x = 0; x < nw; ++x) {
        uint32_t x0 = std::min(2 * x, w - 1), x1 = std::min(2 * x + 1, w - 1);
        uint32_t y0 = std::min(2 * y, h - 1), y1 = std::min(2 * y + 1, h - 1);
        const uint8_t* p[4] = {&src[(size_t(y0) * w + x0) * 4], &src[(size_t(y0) * w + x1) * 4],
                               &src[(size_t(y1) * w + x0) * 4], &src[(size_t(y1) * w + x1) * 4]};
        uint8_t* out = &dst[(size_t(y) * nw + x) * 4];
        for (int c = 0; c < 3; ++c) out[c] = average(p[0][c], p[1][c], p[2][c], p[3][c]);
        out[3] = static_cast<uint8_t>((p[0][3] + p[1][3] + p[2][3] + p[3][3] + 2) / 4);
      }
    levels.push_back(std::move(dst));
    w = nw;
    h = nh;
  }
  return levels;
}

}  // namespace

std::vector<std::vector<uint8_t>> buildSrgbMipChain(const ImageData& image) {
  const auto& lut = srgbDecodeTable();
  return buildMipChain(image, [&](uint8_t a, uint8_t b, uint8_t c, uint8_t d) {
    return linearToSrgb(0.25f * (lut[a] + lut[b] + lut[c] + lut[d]));
  });
}

std::vector<std::vector<uint8_t>> buildLinearMipChain(const ImageData& image) {
  return buildMipChain(image, [](uint8_t a, uint8_t b, uint8_t c, uint8_t d) {
    return static_cast<uint8_t>((a + b + c + d + 2) / 4);
  });
}

}  // namespace sss
