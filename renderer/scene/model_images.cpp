// Image limits and decoding of a model import (model_images.h), with stb_image.
#include "scene/model_images.h"

#include <stb_image.h>

#include <limits>
#include <memory>
#include <utility>

namespace sss::gltf {
namespace {

struct Encoded {
  std::string_view bytes;
  std::string mime;
};

std::string labelOf(const tinygltf::Image& image, size_t index) {
  std::string label = "image " + std::to_string(index);
  if (!image.name.empty()) label += " '" + image.name.substr(0, 64) + "'";
  return label;
}

Encoded encodedBytes(const tinygltf::Model& m, const tinygltf::Image& image, const std::string& label,
                     const ImportContext& ctx) {
  std::string_view bytes;
  if (image.bufferView >= 0) {
    bytes = bufferViewBytes(m, image.bufferView, label, ctx);
  } else {
    bytes = {reinterpret_cast<const char*>(image.image.data()), image.image.size()};
  }
  if (bytes.empty()) ctx.invalid(label + ": no image data");
  // glTF core allows PNG and JPEG; stb would also take GIF, BMP, PSD, TGA... from a hostile file.
  if (bytes.size() >= 8 && bytes.substr(0, 8) == std::string_view("\x89PNG\r\n\x1a\n", 8)) return {bytes, "image/png"};
  if (bytes.size() >= 3 && bytes.substr(0, 3) == std::string_view("\xFF\xD8\xFF", 3)) return {bytes, "image/jpeg"};
  ctx.unsupported(label + ": not a PNG or JPEG image (glTF allows only these)");
}

uint32_t be16(std::string_view b, size_t at) { return (uint32_t(uint8_t(b[at])) << 8) | uint8_t(b[at + 1]); }
uint32_t be32(std::string_view b, size_t at) { return (be16(b, at) << 16) | be16(b, at + 2); }

// Width and height from the file's own header: PNG's IHDR, JPEG's start-of-frame segment. Read
// here rather than by stb, which refuses very large claims with a vague "unknown image type"
// where the limit and its flag should be named. {0, 0} when the header is not there.
std::pair<uint32_t, uint32_t> declaredSize(const Encoded& e) {
  const std::string_view b = e.bytes;
  if (e.mime == "image/png") {
    if (b.size() < 24 || b.substr(12, 4) != "IHDR") return {0, 0};
    return {be32(b, 16), be32(b, 20)};
  }
  // JPEG: segments after SOI (FF D8); SOF0..SOF15 except DHT (C4), JPG (C8) and DAC (CC).
  size_t at = 2;
  while (at + 4 <= b.size()) {
    if (uint8_t(b[at]) != 0xFF) return {0, 0};
    const uint8_t marker = uint8_t(b[at + 1]);
    if (marker == 0xFF) {  // fill byte
      ++at;
      continue;
    }
    if (marker == 0xD8 || (marker >= 0xD0 && marker <= 0xD7) || marker == 0x01) {  // no length
      at += 2;
      continue;
    }
    const uint32_t length = be16(b, at + 2);
    const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (sof) {
      if (at + 9 > b.size()) return {0, 0};
      return {be16(b, at + 7), be16(b, at + 5)};
    }
    if (length < 2) return {0, 0};
    at += 2 + length;
  }
  return {0, 0};
}

std::string stbReason() {
  const char* reason = stbi_failure_reason();
  return reason != nullptr ? reason : "unknown error";
}

}  // namespace

std::vector<ModelImage> decodeModelImages(const tinygltf::Model& m, const ImportLimits& limits,
                                          const ImportContext& ctx) {
  struct Header {
    Encoded encoded;
    int width = 0, height = 0;
  };
  std::vector<Header> headers;
  uint64_t totalBytes = 0;
  for (size_t i = 0; i < m.images.size(); ++i) {
    const std::string label = labelOf(m.images[i], i);
    Header h{encodedBytes(m, m.images[i], label, ctx)};
    if (h.encoded.bytes.size() > size_t(std::numeric_limits<int>::max())) ctx.limit(label + ": larger than 2 GiB");
    const auto [w, hgt] = declaredSize(h.encoded);
    if (w == 0 || hgt == 0) ctx.invalid(label + " does not decode: no image size in its header");
    if (w > limits.maxTextureSide || hgt > limits.maxTextureSide)
      ctx.limit(label + ": " + std::to_string(w) + " x " + std::to_string(hgt) + " pixels, above the " +
                std::to_string(limits.maxTextureSide) + " x " + std::to_string(limits.maxTextureSide) +
                " limit (--max-texture-size)");
    int comp = 0;
    if (!stbi_info_from_memory(reinterpret_cast<const stbi_uc*>(h.encoded.bytes.data()),
                               int(h.encoded.bytes.size()), &h.width, &h.height, &comp))
      ctx.invalid(label + " does not decode: its header is unreadable (" + stbReason() + ")");
    if (uint32_t(h.width) != w || uint32_t(h.height) != hgt)
      ctx.invalid(label + " does not decode: its header is inconsistent");
    totalBytes += uint64_t(h.width) * uint64_t(h.height) * 4;
    if (totalBytes > limits.maxTextureBytes)
      ctx.limit(label + ": the images decode to more than " + std::to_string(limits.maxTextureBytes) +
                " bytes of RGBA8 together (limit --max-texture-bytes)");
    headers.push_back(h);
  }

  std::vector<ModelImage> images;
  images.reserve(headers.size());
  for (size_t i = 0; i < headers.size(); ++i) {
    const Header& h = headers[i];
    ModelImage image;
    image.name = m.images[i].name.empty() ? "image " + std::to_string(i) : m.images[i].name;
    image.mimeType = h.encoded.mime;
    image.pixels.width = uint32_t(h.width);
    image.pixels.height = uint32_t(h.height);
    if (limits.decodeImages) {
      int w = 0, hgt = 0, comp = 0;
      stbi_uc* pixels = stbi_load_from_memory(reinterpret_cast<const stbi_uc*>(h.encoded.bytes.data()),
                                              int(h.encoded.bytes.size()), &w, &hgt, &comp, STBI_rgb_alpha);
      if (pixels == nullptr) ctx.invalid(labelOf(m.images[i], i) + " does not decode: " + stbReason());
      std::unique_ptr<stbi_uc, void (*)(void*)> owner(pixels, stbi_image_free);
      if (w != h.width || hgt != h.height)
        ctx.invalid(labelOf(m.images[i], i) + " decodes to another size than its header says");
      image.pixels.rgba.assign(pixels, pixels + size_t(w) * size_t(hgt) * 4);
    }
    images.push_back(std::move(image));
  }
  return images;
}

}  // namespace sss::gltf
