// Frame encoding: JPEG through TurboJPEG's classic tjCompress2 API (libjpeg-turbo 2.1 in Debian
// 12 has no tj3 API) with 4:2:0 chroma subsampling and the fast integer DCT, and PNG through
// stb_image_write writing into memory.
#include "image_codec.h"

#include <turbojpeg.h>

#include <climits>
#include <memory>
#include <stdexcept>
#include <string>

// A private (static) copy of the PNG writer: libstb.so also exports these symbols, and a
// static copy can neither clash with it nor with another target's copy at link time.
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#include <stb_image_write.h>
#pragma GCC diagnostic pop

namespace sss {
namespace {

struct TjDeleter {
  void operator()(void* handle) const { tjDestroy(handle); }
};
using TjHandle = std::unique_ptr<void, TjDeleter>;

struct TjBufferDeleter {
  void operator()(unsigned char* buf) const { tjFree(buf); }
};

void checkImage(const uint8_t* rgba, uint32_t width, uint32_t height, const char* who) {
  if (rgba == nullptr) throw std::invalid_argument(std::string(who) + ": null pixel pointer");
  if (width == 0 || height == 0) throw std::invalid_argument(std::string(who) + ": empty image");
  // Both libraries take int sizes and an int row pitch of width * 4 bytes.
  if (width > uint32_t(INT_MAX / 4) || height > uint32_t(INT_MAX)) {
    throw std::invalid_argument(std::string(who) + ": image too large");
  }
}

}  // namespace

std::vector<uint8_t> encodeJpeg(const uint8_t* rgba, uint32_t width, uint32_t height, int quality) {
  if (quality < 1 || quality > 100) {
    throw std::invalid_argument("encodeJpeg: quality must be 1..100, got " +
                                std::to_string(quality));
  }
  checkImage(rgba, width, height, "encodeJpeg");

  // One compressor per thread, reused across frames: initialising it allocates the libjpeg
  // state, which is wasteful at streaming frame rates, and a handle is not thread-safe.
  thread_local TjHandle compressor(tjInitCompress());
  if (!compressor) {
    compressor.reset(tjInitCompress());
    if (!compressor) {
      throw std::runtime_error(std::string("encodeJpeg: tjInitCompress failed: ") +
                               tjGetErrorStr2(nullptr));
    }
  }

  unsigned char* out = nullptr;  // TurboJPEG allocates (tjAlloc) and grows it as needed
  unsigned long outSize = 0;
  const int rc = tjCompress2(compressor.get(), rgba, int(width), int(width) * 4, int(height),
                             TJPF_RGBA, &out, &outSize, TJSAMP_420, quality, TJFLAG_FASTDCT);
  std::unique_ptr<unsigned char, TjBufferDeleter> owner(out);  // freed on every path
  if (rc != 0) {
    // A warning-level failure still leaves a usable handle; errors are reported the same way.
    throw std::runtime_error(std::string("encodeJpeg: ") + tjGetErrorStr2(compressor.get()));
  }
  return std::vector<uint8_t>(out, out + outSize);
}

std::vector<uint8_t> encodePng(const uint8_t* rgba, uint32_t width, uint32_t height) {
  checkImage(rgba, width, height, "encodePng");
  std::vector<uint8_t> png;
  auto append = [](void* context, void* data, int size) {
    auto* out = static_cast<std::vector<uint8_t>*>(context);
    const auto* bytes = static_cast<const uint8_t*>(data);
    out->insert(out->end(), bytes, bytes + size);
  };
  if (stbi_write_png_to_func(append, &png, int(width), int(height), 4, rgba, int(width) * 4) == 0) {
    throw std::runtime_error("encodePng: stb_image_write failed");
  }
  return png;
}

}  // namespace sss
