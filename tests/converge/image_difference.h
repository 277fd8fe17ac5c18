// PSNR of a frame against its reference over a mask, on the 8-bit sRGB values as they are sent
// (R, G and B; alpha is always 255): 10 log10(255^2 / MSE). Equal images have MSE 0 and an
// infinite PSNR.
#pragma once

#include <cstddef>

#include "frame_masks.h"
#include "srgb_image.h"

namespace sss::bench {

struct ImageDifference {
  size_t pixels = 0;   // pixels in the mask
  double mse = 0.0;    // mean squared difference per channel, in codes^2
  double psnrDb = 0.0; // +infinity when mse == 0
  bool identical() const { return mse == 0.0; }
};

// Throws std::invalid_argument when the sizes differ or the mask is empty.
ImageDifference compareImages(const RgbaImage& frame, const RgbaImage& reference, const PixelMask& mask);

}  // namespace sss::bench
