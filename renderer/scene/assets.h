// The asset folder: where the head and its textures are found, and proof that they are the
// files we expect (SHA-256), with errors that say what is wrong and how to get the right file.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "scene/mesh.h"

namespace sss {

class AssetError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct AssetFile {
  std::string_view relativePath;  // below the asset folder, e.g. "LeePerrySmith/Map-COL.jpg"
  std::string_view sha256;        // lower-case hex
  std::string_view use;
};

// The files the renderer needs (Lee Perry-Smith head, three.js r186), with their hashes.
const std::array<AssetFile, 5>& requiredAssets();

// Order: explicit override (--assets) > $SSS_ASSET_DIR > the repository's .assets/ that the
// set-up step fills (compiled in as SSS_DEFAULT_ASSET_DIR).
std::filesystem::path resolveAssetDir(const std::optional<std::filesystem::path>& override);

// Throws AssetError naming the missing or corrupt file, the expected hash and how to get it.
void verifyAssets(const std::filesystem::path& assetDir);

std::string sha256Hex(std::string_view bytes);
std::string sha256OfFile(const std::filesystem::path& file);  // throws AssetError if unreadable

// Decodes a JPEG/PNG into RGBA8 (stb_image). Throws AssetError naming the file.
ImageData loadImage(const std::filesystem::path& file);

}  // namespace sss
