// RGBA8 image operations of sss-converge (see srgb_image.h).
#include "srgb_image.h"

#include "srgb_transfer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace sss::bench {

RgbaImage boxDownsampleLinear(const RgbaImage& image, uint32_t factor) {
  if (factor == 0 || image.width % factor != 0 || image.height % factor != 0)
    throw std::invalid_argument("box filter: " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                                " is not a multiple of " + std::to_string(factor));
  RgbaImage out(image.width / factor, image.height / factor);
  const float inverseCount = 1.0f / float(factor * factor);
  for (uint32_t y = 0; y < out.height; ++y)
    for (uint32_t x = 0; x < out.width; ++x) {
      float sum[4] = {0, 0, 0, 0};
      for (uint32_t dy = 0; dy < factor; ++dy)
        for (uint32_t dx = 0; dx < factor; ++dx) {
          const uint8_t* p = image.px(x * factor + dx, y * factor + dy);
          for (int c = 0; c < 3; ++c) sum[c] += sss::srgbToLinear(p[c]);
          sum[3] += p[3];  // alpha is linear already
        }
      uint8_t* q = out.px(x, y);
      for (int c = 0; c < 3; ++c) q[c] = sss::linearToSrgb(sum[c] * inverseCount);
      q[3] = uint8_t(std::lround(sum[3] * inverseCount));
    }
  return out;
}

RgbaImage cropNearest(const RgbaImage& image, uint32_t x, uint32_t y, uint32_t size, uint32_t zoom) {
  size = std::min({size, image.width, image.height});
  x = std::min(x, image.width - size);
  y = std::min(y, image.height - size);
  zoom = std::max(zoom, 1u);
  RgbaImage out(size * zoom, size * zoom);
  for (uint32_t oy = 0; oy < out.height; ++oy)
    for (uint32_t ox = 0; ox < out.width; ++ox)
      std::copy_n(image.px(x + ox / zoom, y + oy / zoom), 4, out.px(ox, oy));
  return out;
}

RgbaImage sideBySide(const std::vector<const RgbaImage*>& images, uint32_t gap) {
  if (images.empty()) return {};
  uint32_t width = 0;
  const uint32_t height = images.front()->height;
  for (const RgbaImage* image : images) {
    if (image->height != height) throw std::invalid_argument("side by side: images of different heights");
    width += image->width;
  }
  width += gap * uint32_t(images.size() - 1);
  RgbaImage out(width, height);
  std::fill(out.rgba.begin(), out.rgba.end(), uint8_t(255));
  uint32_t left = 0;
  for (const RgbaImage* image : images) {
    for (uint32_t y = 0; y < height; ++y)
      std::copy_n(image->px(0, y), size_t(image->width) * 4, out.px(left, y));
    left += image->width + gap;
  }
  return out;
}

}  // namespace sss::bench
