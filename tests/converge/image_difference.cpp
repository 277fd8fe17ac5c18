// PSNR over a mask (see image_difference.h).
#include "image_difference.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace sss::bench {

ImageDifference compareImages(const RgbaImage& frame, const RgbaImage& reference, const PixelMask& mask) {
  if (frame.width != reference.width || frame.height != reference.height || mask.width != frame.width ||
      mask.height != frame.height)
    throw std::invalid_argument("compare: the frame, the reference and the mask differ in size");
  ImageDifference d;
  double sum = 0.0;
  for (size_t i = 0; i < mask.in.size(); ++i) {
    if (!mask.in[i]) continue;
    ++d.pixels;
    for (int c = 0; c < 3; ++c) {
      double e = double(frame.rgba[i * 4 + c]) - double(reference.rgba[i * 4 + c]);
      sum += e * e;
    }
  }
  if (d.pixels == 0) throw std::invalid_argument("compare: the mask is empty");
  d.mse = sum / double(d.pixels * 3);
  d.psnrDb = d.mse == 0.0 ? std::numeric_limits<double>::infinity() : 10.0 * std::log10(255.0 * 255.0 / d.mse);
  return d;
}

}  // namespace sss::bench
