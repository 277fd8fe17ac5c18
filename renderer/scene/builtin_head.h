// The built-in model: the Lee Perry-Smith head as a ModelData, imported through the same path
// as uploads (importModel), with the material the renderer gives it: the albedo, normal and
// specular maps of the asset folder (flipped for three.js's UV convention), skin, not metal.
#pragma once

#include <filesystem>
#include <string_view>

#include "scene/model.h"

namespace sss {

// The id and name scene.model uses for it (its default).
inline constexpr std::string_view kBuiltinModelId = "lee-perry-smith";
inline constexpr std::string_view kBuiltinModelName = "Lee Perry-Smith";

// Throws AssetError naming the file. Without `pixels` the images keep their sizes only (for
// listing the model without decoding three maps).
ModelData loadBuiltinHead(const std::filesystem::path& assetDir, bool pixels = true);

}  // namespace sss
