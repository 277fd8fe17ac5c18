#include "images.h"

#include <cmath>
#include <cstdlib>

#include <turbojpeg.h>

#include "motion_fidelity.h"

namespace sss::test {

std::optional<std::pair<int, int>> jpegSize(const uint8_t* data, size_t size) {
  tjhandle h = tjInitDecompress();
  int w = 0, hgt = 0, subsamp = 0, colorspace = 0;
  int rc = tjDecompressHeader3(h, data, static_cast<unsigned long>(size), &w, &hgt, &subsamp,
                               &colorspace);
  tjDestroy(h);
  if (rc != 0) return std::nullopt;
  return std::pair{w, hgt};
}

namespace {

// sss-load's decoders (server/tools/motion_fidelity.h): the tests read frames as it does.
std::optional<Image> fromLoad(std::optional<load::RgbImage> decoded) {
  if (!decoded) return std::nullopt;
  return Image{int(decoded->width), int(decoded->height), std::move(decoded->rgb)};
}

}  // namespace

std::optional<Image> decodeJpeg(const uint8_t* data, size_t size) { return fromLoad(load::decodeJpeg({data, size})); }

std::optional<Image> decodePng(const uint8_t* data, size_t size) { return fromLoad(load::decodePng({data, size})); }

double meanAbsDiff(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height || a.rgb.empty()) return 1e9;
  double sum = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) sum += std::abs(int(a.rgb[i]) - int(b.rgb[i]));
  return sum / a.rgb.size();
}

double meanAbsDiff(const Image& a, const Image& b, int x0, int x1) {
  if (a.width != b.width || a.height != b.height || a.rgb.empty() || x0 < 0 || x1 > a.width || x0 >= x1) return 1e9;
  double sum = 0;
  for (int y = 0; y < a.height; ++y)
    for (size_t i = (size_t(y) * a.width + x0) * 3; i < (size_t(y) * a.width + x1) * 3; ++i)
      sum += std::abs(int(a.rgb[i]) - int(b.rgb[i]));
  return sum / (double(a.height) * (x1 - x0) * 3);
}

}  // namespace sss::test
