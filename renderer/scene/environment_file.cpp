// HDR environment maps from untrusted bytes (environment_file.h): Radiance through stb_image,
// OpenEXR through tinyexr, both behind our own reading of the header.
#include "scene/environment_file.h"

#include <stb_image.h>
#include <tinyexr.h>

#include <algorithm>
#include <climits>
#include <cstring>
#include <optional>
#include <cmath>
#include <memory>
#include <string>

#include "srgb_transfer.h"

namespace sss {
namespace {

using Kind = EnvironmentFileError::Kind;

constexpr uint32_t kMinHeight = 8;
// Radiance header lines longer than this are refused: stb_image reads at most 1023 characters
// of one and skips the rest, and our reading of the header must end where its does.
constexpr size_t kMaxHeaderLine = 1000;
constexpr size_t kMaxHeaderBytes = 64 * 1024;
constexpr unsigned char kExrMagic[4] = {0x76, 0x2f, 0x31, 0x01};
// Zeros after the bytes tinyexr decodes from (decodeExr).
constexpr size_t kExrReadPadding = 64 * 1024;

[[noreturn]] void fail(Kind kind, std::string_view name, const std::string& message) {
  throw EnvironmentFileError(kind, std::string(name) + ": " + message);
}

std::string sizeText(uint64_t w, uint64_t h) { return std::to_string(w) + " x " + std::to_string(h); }

// The declared size against the limits, then the equirectangular shape: the limit first, so
// that a file far too large is named as such.
void checkSize(std::string_view name, int64_t w, int64_t h, const EnvironmentLimits& limits) {
  if (w <= 0 || h <= 0) fail(Kind::Invalid, name, "the header declares " + std::to_string(w) + " x " + std::to_string(h) + " pixels");
  if (w > limits.maxWidth || h > limits.maxHeight)
    fail(Kind::Limit, name,
         "the header declares " + sizeText(uint64_t(w), uint64_t(h)) + " pixels, above the limit of " +
             sizeText(limits.maxWidth, limits.maxHeight) + " (--max-environment-size)");
  if (w != 2 * h || h < kMinHeight)
    fail(Kind::Invalid, name,
         "the map is " + sizeText(uint64_t(w), uint64_t(h)) +
             " pixels: an equirectangular map is twice as wide as it is tall, at least 16 x 8");
}

// The bytes decoding will allocate, against the file's size (EnvironmentLimits::maxExpansion).
void checkExpansion(std::string_view name, uint64_t decoded, uint64_t fileBytes, uint64_t w, uint64_t h,
                    const EnvironmentLimits& limits) {
  if (decoded <= limits.expansionFloorBytes || decoded <= limits.maxExpansion * fileBytes) return;
  fail(Kind::Limit, name,
       "the header declares " + sizeText(w, h) + " pixels, " + std::to_string(decoded) + " bytes decoded from a file of " +
           std::to_string(fileBytes) + " bytes: more than " + std::to_string(limits.maxExpansion) +
           " times its size, which no real map compresses to (refused as a decompression bomb)");
}

bool startsWith(std::string_view bytes, std::string_view prefix) { return bytes.substr(0, prefix.size()) == prefix; }

bool isExr(std::string_view bytes) {
  return bytes.size() >= 4 && std::equal(kExrMagic, kExrMagic + 4, reinterpret_cast<const unsigned char*>(bytes.data()));
}

// ---- Radiance ----------------------------------------------------------------------------

struct HdrLayout {
  uint32_t width = 0, height = 0;
  size_t dataStart = 0;
};

// Digits only (no sign, no spaces), at most nine of them; nullopt otherwise.
std::optional<int64_t> plainNumber(std::string_view s) {
  if (s.empty() || s.size() > 9) return std::nullopt;
  int64_t v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + (c - '0');
  }
  return v;
}

// The header as stb_image reads it (stbi__hdr_load): the identifier line, lines up to an
// empty one (one of them FORMAT=32-bit_rle_rgbe), then "-Y H +X W". Stricter than stb where
// stb would read something else than we do (long lines, NUL bytes, signs in the size).
HdrLayout readHdrHeader(std::string_view bytes, std::string_view name, const EnvironmentLimits& limits) {
  size_t pos = 0;
  auto line = [&](const char* what) -> std::string_view {
    const size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos || end - pos > kMaxHeaderLine || end > kMaxHeaderBytes)
      fail(Kind::Invalid, name,
           std::string("truncated or corrupt Radiance header: no complete ") + what + " line (lines end in a newline, at most " +
               std::to_string(kMaxHeaderLine) + " characters)");
    std::string_view text = bytes.substr(pos, end - pos);
    if (text.find('\0') != std::string_view::npos) fail(Kind::Invalid, name, "corrupt Radiance header: a NUL byte in it");
    pos = end + 1;
    return text;
  };
  const std::string_view magic = line("identifier");
  // A copy made in text mode (FTP, a Windows tool, git's autocrlf) ends the lines in CR LF, and
  // then the pixel data after them is damaged too: say that, not "not a Radiance file".
  if (magic == "#?RADIANCE\r" || magic == "#?RGBE\r")
    fail(Kind::Invalid, name,
         "corrupt Radiance header: its lines end in CR LF (a copy made in text mode?); Radiance ends them in LF alone");
  if (magic != "#?RADIANCE" && magic != "#?RGBE")
    fail(Kind::Unsupported, name, "not a Radiance .hdr file (its first line is not #?RADIANCE or #?RGBE)");
  bool rgbe = false;
  for (;;) {
    const std::string_view text = line("header");
    if (text.empty()) break;
    if (text.starts_with("FORMAT=")) {
      if (text != "FORMAT=32-bit_rle_rgbe")
        fail(Kind::Unsupported, name, "Radiance " + std::string(text) + " is not read (only FORMAT=32-bit_rle_rgbe)");
      rgbe = true;
    }
  }
  if (!rgbe) fail(Kind::Unsupported, name, "the Radiance header has no FORMAT=32-bit_rle_rgbe line");
  const std::string_view resolution = line("resolution");
  // "-Y H +X W": rows top to bottom, columns left to right (the only layout stb_image reads).
  std::optional<int64_t> h, w;
  if (resolution.starts_with("-Y ")) {
    std::string_view rest = resolution.substr(3);
    const size_t space = rest.find(' ');
    h = plainNumber(rest.substr(0, space));
    if (space != std::string_view::npos) {
      rest = rest.substr(space);
      while (rest.starts_with(' ')) rest.remove_prefix(1);
      if (rest.starts_with("+X ")) w = plainNumber(rest.substr(3));
    }
  }
  if (!h || !w)
    fail(Kind::Unsupported, name,
         "the Radiance resolution line '" + toValidUtf8(resolution.substr(0, 60)) +
             "' is not '-Y HEIGHT +X WIDTH' (the only orientation read)");
  checkSize(name, *w, *h, limits);
  checkExpansion(name, uint64_t(*w) * uint64_t(*h) * 12, bytes.size(), uint64_t(*w), uint64_t(*h), limits);
  return {uint32_t(*w), uint32_t(*h), pos};
}

// Walks the pixel data as stb_image will decode it, so that a file stb would read past its
// end (stb_image then reads zeros, and loops forever on a run-length scan line that never
// fills) is refused with the scan line where it ends.
void checkHdrData(std::string_view bytes, std::string_view name, const HdrLayout& layout) {
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  const size_t size = bytes.size();
  const uint32_t w = layout.width, h = layout.height;
  size_t pos = layout.dataStart;
  auto truncated = [&](uint32_t row) {
    fail(Kind::Invalid, name,
         "truncated: the pixel data ends in scan line " + std::to_string(row) + " of " + std::to_string(h) + " (" +
             std::to_string(size) + " bytes)");
  };
  for (uint32_t row = 0; row < h; ++row) {
    if (pos + 4 > size) truncated(row);
    if (b[pos] != 2 || b[pos + 1] != 2 || (b[pos + 2] & 0x80) != 0) {
      // Not run-length encoded: stb_image then reads the whole map as flat RGBE pixels.
      if (row != 0)
        fail(Kind::Invalid, name, "corrupt: scan line " + std::to_string(row) + " is not run-length encoded like the first");
      if ((size - pos) / 4 < uint64_t(w) * h) truncated(uint32_t(((size - pos) / 4) / w));
      return;
    }
    const uint32_t length = (uint32_t(b[pos + 2]) << 8) | b[pos + 3];
    if (length != w)
      fail(Kind::Invalid, name,
           "corrupt: scan line " + std::to_string(row) + " says it is " + std::to_string(length) + " pixels wide, not " +
               std::to_string(w));
    pos += 4;
    for (int component = 0; component < 4; ++component) {
      uint32_t x = 0;
      while (x < w) {
        if (pos >= size) truncated(row);
        uint32_t count = b[pos++];
        const bool run = count > 128;
        if (run) count -= 128;
        if (count > w - x)
          fail(Kind::Invalid, name, "corrupt: a run-length run in scan line " + std::to_string(row) + " overruns it");
        if (run) {
          if (pos >= size) truncated(row);
          ++pos;
        } else {
          if (size - pos < count) truncated(row);
          pos += count;
        }
        x += count;
      }
    }
  }
}

EnvironmentImage decodeHdr(std::string_view bytes, std::string_view name, const EnvironmentLimits& limits) {
  const HdrLayout layout = readHdrHeader(bytes, name, limits);
  checkHdrData(bytes, name, layout);
  if (bytes.size() > size_t(INT_MAX)) fail(Kind::Limit, name, "the file is larger than 2 GiB");
  int w = 0, h = 0, n = 0;
  float* data = stbi_loadf_from_memory(reinterpret_cast<const stbi_uc*>(bytes.data()), int(bytes.size()), &w, &h, &n, 3);
  if (!data) {
    const char* reason = stbi_failure_reason();
    fail(Kind::Invalid, name, std::string("does not decode: ") + (reason ? reason : "stb_image failed"));
  }
  std::unique_ptr<float, void (*)(void*)> owner(data, stbi_image_free);
  if (uint32_t(w) != layout.width || uint32_t(h) != layout.height)
    fail(Kind::Invalid, name, "decoded as " + sizeText(uint64_t(w), uint64_t(h)) + ", not as its header says");
  return {layout.width, layout.height, std::vector<float>(data, data + size_t(w) * size_t(h) * 3)};
}

// ---- OpenEXR ---------------------------------------------------------------------------

struct ExrError {
  const char* text = nullptr;
  ~ExrError() {
    if (text) FreeEXRErrorMessage(text);
  }
  std::string str() const { return text ? text : "tinyexr gave no reason"; }
};

// Freed whether or not the parse succeeded: tinyexr fills the header (channels, pixel types,
// attributes) from what it read even when it then reports an error.
struct ExrHeader {
  EXRHeader header;
  ExrHeader() { InitEXRHeader(&header); }
  ~ExrHeader() { FreeEXRHeader(&header); }
};

struct ExrImage {
  EXRImage image;
  bool loaded = false;
  ExrImage() { InitEXRImage(&image); }
  ~ExrImage() {
    if (loaded) FreeEXRImage(&image);
  }
};

Kind kindOf(int code) {
  return code == TINYEXR_ERROR_UNSUPPORTED_FORMAT || code == TINYEXR_ERROR_UNSUPPORTED_FEATURE ? Kind::Unsupported
                                                                                                : Kind::Invalid;
}

struct ExrLayout {
  uint32_t width = 0, height = 0;
  int channel[3] = {-1, -1, -1};  // R, G, B
};

// The version and the header, and everything about them that decides whether we decode: the
// data window against the limits, the channels, the bytes that decoding them would allocate.
ExrLayout readExrHeader(std::string_view bytes, std::string_view name, const EnvironmentLimits& limits, ExrHeader& h) {
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  EXRVersion version;
  if (int code = ParseEXRVersionFromMemory(&version, data, bytes.size()); code != TINYEXR_SUCCESS)
    fail(Kind::Invalid, name, "not a valid OpenEXR version field (tinyexr error " + std::to_string(code) + ")");
  if (version.multipart) fail(Kind::Unsupported, name, "multi-part OpenEXR files are not read");
  if (version.non_image) fail(Kind::Unsupported, name, "deep OpenEXR files are not read");
  if (version.tiled) fail(Kind::Unsupported, name, "tiled OpenEXR files are not read (save the map as scan lines)");
  ExrError err;
  if (int code = ParseEXRHeaderFromMemory(&h.header, &version, data, bytes.size(), &err.text); code != TINYEXR_SUCCESS)
    fail(kindOf(code), name, "the OpenEXR header does not read: " + err.str());
  const EXRBox2i& dw = h.header.data_window;
  const int64_t w = int64_t(dw.max_x) - dw.min_x + 1, hh = int64_t(dw.max_y) - dw.min_y + 1;
  checkSize(name, w, hh, limits);
  ExrLayout layout{uint32_t(w), uint32_t(hh)};
  const char* names[3] = {"R", "G", "B"};
  std::string all;
  for (int i = 0; i < h.header.num_channels; ++i) {
    const EXRChannelInfo& c = h.header.channels[i];
    all += (all.empty() ? "" : ", ") + toValidUtf8(std::string_view(c.name, strnlen(c.name, sizeof c.name)).substr(0, 40));
    for (int k = 0; k < 3; ++k)
      if (std::string_view(c.name) == names[k]) layout.channel[k] = i;
    if (c.x_sampling != 1 || c.y_sampling != 1)
      fail(Kind::Unsupported, name, "channel '" + toValidUtf8(c.name) + "' is subsampled; only full-resolution channels are read");
  }
  for (int k = 0; k < 3; ++k) {
    if (layout.channel[k] < 0)
      fail(Kind::Unsupported, name, "the map has no " + std::string(names[k]) + " channel (R, G and B are read; it has " +
                                        (all.empty() ? std::string("none") : all) + ")");
    if (h.header.pixel_types[layout.channel[k]] == TINYEXR_PIXELTYPE_UINT)
      fail(Kind::Unsupported, name, "channel " + std::string(names[k]) + " holds integers; HDR maps are HALF or FLOAT");
  }
  // tinyexr decodes every channel, each as 4 bytes a pixel once HALF is asked for as FLOAT.
  const uint64_t decoded = uint64_t(w) * uint64_t(hh) * uint64_t(h.header.num_channels) * 4;
  if (decoded > limits.maxDecodedBytes)
    fail(Kind::Limit, name,
         "decoding its " + std::to_string(h.header.num_channels) + " channels of " + sizeText(uint64_t(w), uint64_t(hh)) +
             " pixels would take " + std::to_string(decoded) + " bytes, above the limit of " +
             std::to_string(limits.maxDecodedBytes) + " (--max-environment-size)");
  checkExpansion(name, decoded, bytes.size(), uint64_t(w), uint64_t(hh), limits);
  for (int i = 0; i < h.header.num_channels; ++i)
    if (h.header.pixel_types[i] == TINYEXR_PIXELTYPE_HALF) h.header.requested_pixel_types[i] = TINYEXR_PIXELTYPE_FLOAT;
  return layout;
}

EnvironmentImage decodeExr(std::string_view bytes, std::string_view name, const EnvironmentLimits& limits) {
  ExrHeader h;
  const ExrLayout layout = readExrHeader(bytes, name, limits, h);
  // Debian's tinyexr (1.0.1) reads past the end of a chunk in its PIZ decoder before it checks
  // the chunk's length (up to its 8 KiB bitmap and a length field; found by fuzz_environment):
  // the pixels are decoded from a copy followed by zeros, so such a read stays in our buffer
  // and the chunk is then refused as corrupt. tinyexr is told the file's own size.
  std::string padded;
  padded.reserve(bytes.size() + kExrReadPadding);
  padded.append(bytes).append(kExrReadPadding, '\0');
  ExrImage image;
  ExrError err;
  // tinyexr frees a half-decoded image itself when a chunk fails, but only the channels the
  // image says it has, and it sets that count on success alone: without this the channel
  // buffers of every failed decode would leak (found by fuzz_environment).
  image.image.num_channels = h.header.num_channels;
  if (int code = LoadEXRImageFromMemory(&image.image, &h.header, reinterpret_cast<const unsigned char*>(padded.data()),
                                        bytes.size(), &err.text);
      code != TINYEXR_SUCCESS)
    fail(kindOf(code), name, "the OpenEXR pixels do not decode: " + err.str());
  image.loaded = true;
  if (image.image.images == nullptr || uint32_t(image.image.width) != layout.width ||
      uint32_t(image.image.height) != layout.height)
    fail(Kind::Invalid, name, "the OpenEXR pixels do not decode to the data window's " + sizeText(layout.width, layout.height));
  EnvironmentImage map{layout.width, layout.height, std::vector<float>(size_t(layout.width) * layout.height * 3)};
  for (int k = 0; k < 3; ++k) {
    const float* src = reinterpret_cast<const float*>(image.image.images[layout.channel[k]]);
    for (size_t i = 0; i < size_t(layout.width) * layout.height; ++i) map.rgb[i * 3 + size_t(k)] = src[i];
  }
  return map;
}

// Every pixel finite; negatives (rounding in some tools) to 0.
void checkFinite(EnvironmentImage& map, std::string_view name) {
  for (size_t i = 0; i < map.rgb.size(); ++i) {
    float& v = map.rgb[i];
    if (!std::isfinite(v)) {
      const size_t pixel = i / 3;
      fail(Kind::Invalid, name,
           std::string("pixel (") + std::to_string(pixel % map.width) + ", " + std::to_string(pixel / map.width) + ") is " +
               (std::isnan(v) ? "NaN" : "infinite") + ": an environment's every pixel must be a finite radiance");
    }
    v = std::max(v, 0.0f);
  }
}

}  // namespace

std::string_view toString(EnvironmentFormat format) { return format == EnvironmentFormat::Exr ? "exr" : "hdr"; }
std::string_view extensionOf(EnvironmentFormat format) { return format == EnvironmentFormat::Exr ? ".exr" : ".hdr"; }

EnvironmentFileInfo inspectEnvironmentFile(std::string_view bytes, std::string_view name, const EnvironmentLimits& limits) {
  if (isExr(bytes)) {
    ExrHeader h;
    const ExrLayout layout = readExrHeader(bytes, name, limits, h);
    return {EnvironmentFormat::Exr, layout.width, layout.height};
  }
  if (startsWith(bytes, "#?")) {
    const HdrLayout layout = readHdrHeader(bytes, name, limits);
    return {EnvironmentFormat::Hdr, layout.width, layout.height};
  }
  if (bytes.empty()) fail(Kind::Invalid, name, "the file is empty");
  fail(Kind::Unsupported, name,
       "not a Radiance .hdr (#?RADIANCE) or OpenEXR .exr (76 2f 31 01) file: its first bytes are '" +
           toValidUtf8(bytes.substr(0, 8)) + "'");
}

EnvironmentImage decodeEnvironmentFile(std::string_view bytes, std::string_view name, const EnvironmentLimits& limits,
                                       EnvironmentFileInfo* info) {
  const EnvironmentFileInfo found = inspectEnvironmentFile(bytes, name, limits);
  EnvironmentImage map;
  try {
    map = found.format == EnvironmentFormat::Exr ? decodeExr(bytes, name, limits) : decodeHdr(bytes, name, limits);
  } catch (const std::bad_alloc&) {
    fail(Kind::Limit, name, "not enough memory to decode " + sizeText(found.width, found.height) + " pixels");
  }
  checkFinite(map, name);
  if (info) *info = found;
  return map;
}

std::vector<uint8_t> environmentThumbnail(const EnvironmentImage& map, uint32_t width, uint32_t height) {
  std::vector<glm::vec3> box(size_t(width) * height, glm::vec3(0.0f));
  if (map.width == 0 || map.height == 0) return std::vector<uint8_t>(box.size() * 4, 0);
  for (uint32_t oy = 0; oy < height; ++oy) {
    const uint32_t y0 = uint32_t(uint64_t(oy) * map.height / height);
    const uint32_t y1 = std::max(y0 + 1, uint32_t(uint64_t(oy + 1) * map.height / height));
    for (uint32_t ox = 0; ox < width; ++ox) {
      const uint32_t x0 = uint32_t(uint64_t(ox) * map.width / width);
      const uint32_t x1 = std::max(x0 + 1, uint32_t(uint64_t(ox + 1) * map.width / width));
      glm::dvec3 sum(0.0);
      for (uint32_t y = y0; y < std::min(y1, map.height); ++y)
        for (uint32_t x = x0; x < std::min(x1, map.width); ++x) sum += glm::dvec3(map.at(x, y));
      box[size_t(oy) * width + ox] = glm::vec3(sum / double(uint64_t(y1 - y0) * (x1 - x0)));
    }
  }
  const glm::vec3 luma{0.2126f, 0.7152f, 0.0722f};
  double logSum = 0.0;
  for (const glm::vec3& c : box) logSum += std::log(1e-4 + double(glm::dot(c, luma)));
  const float exposure = box.empty() ? 1.0f : float(0.18 / std::exp(logSum / double(box.size())));
  std::vector<uint8_t> rgba(box.size() * 4);
  for (size_t i = 0; i < box.size(); ++i) {
    const glm::vec3 c = box[i] * exposure;
    const float l = glm::dot(c, luma);
    const glm::vec3 mapped = l > 0.0f ? c * (1.0f / (1.0f + l)) : glm::vec3(0.0f);
    rgba[i * 4] = linearToSrgb(mapped.r);
    rgba[i * 4 + 1] = linearToSrgb(mapped.g);
    rgba[i * 4 + 2] = linearToSrgb(mapped.b);
    rgba[i * 4 + 3] = 255;
  }
  return rgba;
}

}  // namespace sss
