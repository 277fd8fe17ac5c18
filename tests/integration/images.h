// Decoding what the server sends, to check sizes and compare images.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace sss::test {

struct Image {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;  // 3 bytes a pixel
};

// Header only (tjDecompressHeader3): the size a JPEG claims.
std::optional<std::pair<int, int>> jpegSize(const uint8_t* data, size_t size);
std::optional<Image> decodeJpeg(const uint8_t* data, size_t size);
std::optional<Image> decodePng(const uint8_t* data, size_t size);
// Mean absolute difference per channel (0..255); a large value when sizes differ.
double meanAbsDiff(const Image& a, const Image& b);
// The same over columns [x0, x1) of both images (e.g. one side of a comparison's split).
double meanAbsDiff(const Image& a, const Image& b, int x0, int x1);

inline std::optional<Image> decodeJpeg(const std::string& s) {
  return decodeJpeg(reinterpret_cast<const uint8_t*>(s.data()), s.size());
}
inline std::optional<Image> decodeJpeg(const std::vector<uint8_t>& v) {
  return decodeJpeg(v.data(), v.size());
}

}  // namespace sss::test
