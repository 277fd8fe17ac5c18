#include "ssim.h"

#include <cstddef>

namespace sss::bench {

std::vector<uint8_t> luma(const uint8_t* p, uint32_t width, uint32_t height, int channels) {
  std::vector<uint8_t> y(size_t(width) * height);
  for (size_t i = 0; i < y.size(); ++i, p += channels)
    y[i] = uint8_t((77 * p[0] + 150 * p[1] + 29 * p[2] + 128) >> 8);
  return y;
}

double ssim(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b, uint32_t width, uint32_t height) {
  constexpr double c1 = (0.01 * 255) * (0.01 * 255), c2 = (0.03 * 255) * (0.03 * 255);
  constexpr uint32_t kWindow = 8, kStep = 4;
  double sum = 0;
  size_t windows = 0;
  for (uint32_t y0 = 0; y0 + kWindow <= height; y0 += kStep) {
    for (uint32_t x0 = 0; x0 + kWindow <= width; x0 += kStep) {
      double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
      for (uint32_t y = y0; y < y0 + kWindow; ++y) {
        const uint8_t* pa = a.data() + size_t(y) * width + x0;
        const uint8_t* pb = b.data() + size_t(y) * width + x0;
        for (uint32_t x = 0; x < kWindow; ++x) {
          sa += pa[x];
          sb += pb[x];
          saa += double(pa[x]) * pa[x];
          sbb += double(pb[x]) * pb[x];
          sab += double(pa[x]) * pb[x];
        }
      }
      const double n = kWindow * kWindow;
      const double ma = sa / n, mb = sb / n;
      const double va = saa / n - ma * ma, vb = sbb / n - mb * mb, cov = sab / n - ma * mb;
      sum += ((2 * ma * mb + c1) * (2 * cov + c2)) / ((ma * ma + mb * mb + c1) * (va + vb + c2));
      ++windows;
    }
  }
  return windows ? sum / double(windows) : 1.0;
}

}  // namespace sss::bench
