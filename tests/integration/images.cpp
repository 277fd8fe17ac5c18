#include "images.h"

#include <cmath>
#include <cstdlib>

#include <turbojpeg.h>

#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#include <stb_image.h>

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

std::optional<Image> decodeJpeg(const uint8_t* data, size_t size) {
  auto dims = jpegSize(data, size);
  if (!dims) return std::nullopt;
  Image img;
  img.width = dims->first;
  img.height = dims->second;
  img.rgb.resize(size_t(img.width) * img.height * 3);
  tjhandle h = tjInitDecompress();
  int rc = tjDecompress2(h, data, static_cast<unsigned long>(size), img.rgb.data(), img.width, 0,
                         img.height, TJPF_RGB, 0);
  tjDestroy(h);
  if (rc != 0) return std::nullopt;
  return img;
}

std::optional<Image> decodePng(const uint8_t* data, size_t size) {
  int w = 0, h = 0, n = 0;
  unsigned char* px = stbi_load_from_memory(data, static_cast<int>(size), &w, &h, &n, 3);
  if (!px) return std::nullopt;
  Image img{w, h, std::vector<uint8_t>(px, px + size_t(w) * h * 3)};
  stbi_image_free(px);
  return img;
}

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
