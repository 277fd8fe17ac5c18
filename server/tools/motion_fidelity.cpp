// Decoding and comparing streamed frames against stills (motion_fidelity.h).
#include "motion_fidelity.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <stb_image.h>
#include <turbojpeg.h>

namespace sss::load {

std::optional<RgbImage> decodeJpeg(std::span<const uint8_t> bytes) {
  tjhandle h = tjInitDecompress();
  if (!h) return std::nullopt;
  int w = 0, ht = 0, subsampling = 0, colorspace = 0;
  std::optional<RgbImage> out;
  const auto size = static_cast<unsigned long>(bytes.size());
  if (tjDecompressHeader3(h, bytes.data(), size, &w, &ht, &subsampling, &colorspace) == 0 && w > 0 && ht > 0) {
    RgbImage img{uint32_t(w), uint32_t(ht), std::vector<uint8_t>(size_t(w) * size_t(ht) * 3)};
    if (tjDecompress2(h, bytes.data(), size, img.rgb.data(), w, 0, ht, TJPF_RGB, 0) == 0) out = std::move(img);
  }
  tjDestroy(h);
  return out;
}

std::optional<RgbImage> decodePng(std::span<const uint8_t> bytes) {
  static constexpr uint8_t kMagic[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() < 8 || !std::equal(kMagic, kMagic + 8, bytes.begin())) return std::nullopt;
  int w = 0, h = 0, n = 0;
  stbi_uc* px = stbi_load_from_memory(bytes.data(), int(bytes.size()), &w, &h, &n, 3);
  if (!px) return std::nullopt;
  RgbImage img{uint32_t(w), uint32_t(h), std::vector<uint8_t>(px, px + size_t(w) * size_t(h) * 3)};
  stbi_image_free(px);
  return img;
}

std::optional<RgbImage> decodeVp8(bench::Vp8Decoder& decoder, std::span<const uint8_t> unit) {
  bench::DecodedPicture picture;
  if (!decoder.decode(unit, picture)) return std::nullopt;
  RgbImage out{picture.width, picture.height, std::vector<uint8_t>(size_t(picture.width) * picture.height * 3)};
  for (size_t i = 0, n = size_t(picture.width) * picture.height; i < n; ++i)
    std::copy_n(&picture.rgba[i * 4], 3, &out.rgb[i * 3]);
  return out;
}

RgbImage scaleBilinear(const RgbImage& image, uint32_t width, uint32_t height) {
  if (image.width == 0 || image.height == 0) throw std::invalid_argument("scaleBilinear: an empty image");
  RgbImage out{width, height, std::vector<uint8_t>(size_t(width) * height * 3)};
  const double sx = double(image.width) / width, sy = double(image.height) / height;
  for (uint32_t y = 0; y < height; ++y) {
    const double fy = std::clamp((y + 0.5) * sy - 0.5, 0.0, double(image.height - 1));
    const uint32_t y0 = uint32_t(fy), y1 = std::min(y0 + 1, image.height - 1);
    const double ty = fy - y0;
    for (uint32_t x = 0; x < width; ++x) {
      const double fx = std::clamp((x + 0.5) * sx - 0.5, 0.0, double(image.width - 1));
      const uint32_t x0 = uint32_t(fx), x1 = std::min(x0 + 1, image.width - 1);
      const double tx = fx - x0;
      for (int c = 0; c < 3; ++c) {
        auto at = [&](uint32_t px, uint32_t py) { return double(image.rgb[(size_t(py) * image.width + px) * 3 + c]); };
        const double top = at(x0, y0) + (at(x1, y0) - at(x0, y0)) * tx;
        const double bottom = at(x0, y1) + (at(x1, y1) - at(x0, y1)) * tx;
        out.rgb[(size_t(y) * width + x) * 3 + c] = uint8_t(std::lround(top + (bottom - top) * ty));
      }
    }
  }
  return out;
}

std::vector<uint8_t> geometryMask(const RgbImage& depthView) {
  std::vector<uint8_t> mask(size_t(depthView.width) * depthView.height);
  for (size_t i = 0; i < mask.size(); ++i)
    mask[i] = depthView.rgb[i * 3] > 0 || depthView.rgb[i * 3 + 1] > 0 || depthView.rgb[i * 3 + 2] > 0;
  return mask;
}

double psnrOverMask(const RgbImage& a, const RgbImage& b, const std::vector<uint8_t>& mask) {
  if (a.width != b.width || a.height != b.height || mask.size() != size_t(a.width) * a.height)
    throw std::invalid_argument("psnrOverMask: the images and the mask differ in size");
  double sum = 0.0;
  size_t n = 0;
  for (size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i]) continue;
    for (size_t c = 0; c < 3; ++c) {
      const double d = double(a.rgb[i * 3 + c]) - double(b.rgb[i * 3 + c]);
      sum += d * d;
    }
    n += 3;
  }
  if (n == 0) throw std::invalid_argument("psnrOverMask: the mask is empty");
  if (sum == 0.0) return std::numeric_limits<double>::infinity();
  return 10.0 * std::log10(255.0 * 255.0 / (sum / double(n)));
}

}  // namespace sss::load
