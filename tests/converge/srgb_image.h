// RGBA8 images as the renderer reads them back (sRGB-encoded, alpha 255, top row first) and the
// operations sss-converge needs on them: the 4x4 box filter in linear light that turns a render
// at four times the size into the reference, and nearest-neighbour crops for the docs.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace sss::bench {

struct RgbaImage {
  uint32_t width = 0, height = 0;
  std::vector<uint8_t> rgba;  // width * height * 4

  RgbaImage() = default;
  RgbaImage(uint32_t w, uint32_t h) : width(w), height(h), rgba(size_t(w) * h * 4, 0) {}
  RgbaImage(uint32_t w, uint32_t h, const uint8_t* pixels)
      : width(w), height(h), rgba(pixels, pixels + size_t(w) * h * 4) {}
  uint8_t* px(uint32_t x, uint32_t y) { return &rgba[(size_t(y) * width + x) * 4]; }
  const uint8_t* px(uint32_t x, uint32_t y) const { return &rgba[(size_t(y) * width + x) * 4]; }
  bool operator==(const RgbaImage&) const = default;
};

// Each factor x factor block averaged in linear light (decode, mean, encode with the sRGB
// transfer function of srgb_transfer.h, as the textures' mip chains are built): what a display
// would show of a supersampled image. Throws std::invalid_argument unless both sides divide.
RgbaImage boxDownsampleLinear(const RgbaImage& image, uint32_t factor);

// The size x size square at (x, y) (clamped into the image), each pixel repeated `zoom` times
// per side, so the pixel structure of an edge stays visible in a document.
RgbaImage cropNearest(const RgbaImage& image, uint32_t x, uint32_t y, uint32_t size, uint32_t zoom);

// Images of equal height side by side with a `gap`-pixel white gutter.
RgbaImage sideBySide(const std::vector<const RgbaImage*>& images, uint32_t gap);

}  // namespace sss::bench
