// The asset folder: where it is (override > $SSS_ASSET_DIR > compiled-in default), proof that it
// holds the exact files the renderer was tuned on (SHA-256 via OpenSSL's EVP digest API), and
// image decoding into RGBA8 (stb_image).
#include "scene/assets.h"

#include <openssl/evp.h>
#include <stb_image.h>

#include <cstdlib>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <vector>

#ifndef SSS_DEFAULT_ASSET_DIR
#define SSS_DEFAULT_ASSET_DIR ".assets"
#endif

namespace sss {
namespace {

namespace fs = std::filesystem;

// The single place that tells the user how to obtain the files; every asset error ends with it.
constexpr std::string_view kHowToGetAssets =
    "set SSS_ASSET_DIR to a folder holding LeePerrySmith/, or run .ci/setup, which copies them "
    "from SSS_ASSET_DIR or downloads three.js r186 examples/models/gltf/LeePerrySmith/";

struct MdCtxDeleter {
  void operator()(EVP_MD_CTX* ctx) const { EVP_MD_CTX_free(ctx); }
};
using MdCtx = std::unique_ptr<EVP_MD_CTX, MdCtxDeleter>;

// Incremental SHA-256 so that files are hashed in chunks rather than read whole.
class Sha256 {
 public:
  Sha256() : ctx_(EVP_MD_CTX_new()) {
    if (!ctx_ || EVP_DigestInit_ex(ctx_.get(), EVP_sha256(), nullptr) != 1) {
      throw std::runtime_error("OpenSSL: cannot initialise SHA-256");
    }
  }
  void update(const void* data, size_t size) {
    if (size != 0 && EVP_DigestUpdate(ctx_.get(), data, size) != 1) {
      throw std::runtime_error("OpenSSL: SHA-256 update failed");
    }
  }
  std::string hex() {
    unsigned char digest[EVP_MAX_MD_SIZE];
    unsigned int len = 0;
    if (EVP_DigestFinal_ex(ctx_.get(), digest, &len) != 1) {
      throw std::runtime_error("OpenSSL: SHA-256 final failed");
    }
    static constexpr char kHex[] = "0123456789abcdef";
    std::string out;
    out.reserve(2 * len);
    for (unsigned int i = 0; i < len; ++i) {
      out.push_back(kHex[digest[i] >> 4]);
      out.push_back(kHex[digest[i] & 0xF]);
    }
    return out;
  }

 private:
  MdCtx ctx_;
};

std::vector<unsigned char> readWholeFile(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw AssetError("cannot open " + file.string());
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
  if (in.bad()) throw AssetError("cannot read " + file.string());
  return bytes;
}

}  // namespace

const std::array<AssetFile, 5>& requiredAssets() {
  // Hashes of three.js r186 examples/models/gltf/LeePerrySmith/ (see shared/assets/README.md).
  static const std::array<AssetFile, 5> kAssets{{
      {"LeePerrySmith/LeePerrySmith.glb",
       "402b8a8ac9f03232e6d64b5962929703a069daf99d3c49ac8eb0e48bedc9c576", "head mesh (glTF 2.0)"},
      {"LeePerrySmith/Map-COL.jpg",
       "e976d73b31407f8d0967412bf468019ed26a5d5a32cf5811aabff7e816458a65", "albedo (sRGB)"},
      {"LeePerrySmith/Map-SPEC.jpg",
       "cbb96b60e355b804d9b6c7338372d13ec8cc7adf664f50a00a3d32c66afd293a", "specular map"},
      {"LeePerrySmith/Infinite-Level_02_Tangent_SmoothUV.jpg",
       "36925e51ad9b324b94e8faf4692da1b4132809f2762bb8d5bd549ffd215d4ca6",
       "tangent-space normal map"},
      {"LeePerrySmith/LeePerrySmith_License.txt",
       "7cf4da43a6ae6d32f7f7d063fe129a19468af6f4fe7c53b937f83959709fcb50",
       "licence notice (CC BY 3.0)"},
  }};
  return kAssets;
}

fs::path resolveAssetDir(const std::optional<fs::path>& override) {
  if (override && !override->empty()) return *override;
  if (const char* env = std::getenv("SSS_ASSET_DIR"); env != nullptr && *env != '\0') {
    return fs::path(env);
  }
  return fs::path(SSS_DEFAULT_ASSET_DIR);
}

void verifyAssets(const fs::path& assetDir) {
  // Check every file before failing, so one run lists everything that needs fixing.
  std::vector<std::string> problems;
  for (const AssetFile& asset : requiredAssets()) {
    const fs::path file = assetDir / fs::path(asset.relativePath);
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) {
      problems.push_back(file.string() + " is missing (" + std::string(asset.use) +
                         "; expected SHA-256 " + std::string(asset.sha256) + ")");
      continue;
    }
    std::string actual;
    try {
      actual = sha256OfFile(file);
    } catch (const AssetError& e) {
      problems.push_back(std::string(e.what()) + " (expected SHA-256 " + std::string(asset.sha256) +
                         ")");
      continue;
    }
    if (actual != asset.sha256) {
      problems.push_back(file.string() + " is not the expected file (" + std::string(asset.use) +
                         "): SHA-256 " + actual + ", expected " + std::string(asset.sha256));
    }
  }
  if (problems.empty()) return;

  std::ostringstream msg;
  msg << "asset folder " << assetDir.string() << " is not usable:";
  for (const std::string& p : problems) msg << "\n  " << p;
  msg << "\nTo get the assets: " << kHowToGetAssets;
  throw AssetError(msg.str());
}

std::string sha256Hex(std::string_view bytes) {
  Sha256 h;
  h.update(bytes.data(), bytes.size());
  return h.hex();
}

std::string sha256OfFile(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw AssetError("cannot open " + file.string());
  Sha256 h;
  std::vector<char> buf(1 << 16);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    h.update(buf.data(), static_cast<size_t>(in.gcount()));
  }
  if (in.bad()) throw AssetError("cannot read " + file.string());
  return h.hex();
}

ImageData loadImage(const fs::path& file) {
  // Read the bytes ourselves so that "cannot open" and "cannot decode" are distinct errors;
  // stb's own fopen path would report both as a decode failure.
  const std::vector<unsigned char> bytes = readWholeFile(file);
  if (bytes.size() > static_cast<size_t>(std::numeric_limits<int>::max())) {
    throw AssetError(file.string() + ": image file too large");
  }
  int w = 0, h = 0, channels = 0;
  // Always expand to RGBA8: every texture is uploaded as R8G8B8A8 whatever the file holds.
  stbi_uc* pixels = stbi_load_from_memory(bytes.data(), static_cast<int>(bytes.size()), &w, &h,
                                          &channels, STBI_rgb_alpha);
  if (pixels == nullptr) {
    const char* reason = stbi_failure_reason();
    throw AssetError(file.string() +
                     ": cannot decode image: " + (reason != nullptr ? reason : "unknown error"));
  }
  std::unique_ptr<stbi_uc, void (*)(void*)> owner(pixels, stbi_image_free);
  if (w <= 0 || h <= 0) throw AssetError(file.string() + ": image has no pixels");

  ImageData image;
  image.width = static_cast<uint32_t>(w);
  image.height = static_cast<uint32_t>(h);
  image.rgba.assign(pixels, pixels + size_t(image.width) * image.height * 4);
  return image;
}

}  // namespace sss
