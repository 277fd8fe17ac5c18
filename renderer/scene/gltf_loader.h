// Loads the head mesh from a glTF 2.0 binary through the model import (model_import.h):
// positions, normals and UVs of every triangle primitive in the default scene, node
// transforms applied, tangents computed, merged into one indexed mesh.
#pragma once

#include <filesystem>
#include <string_view>

#include "scene/mesh.h"

namespace sss {

// Throws AssetError naming the file and what is wrong with it (corrupt, no mesh, missing
// POSITION/NORMAL/TEXCOORD_0, index out of range...).
MeshData loadGltfMesh(const std::filesystem::path& file);
// The same from bytes already in memory (used by the loader's fuzz target); `name` is for errors.
MeshData loadGltfMeshFromMemory(std::string_view bytes, std::string_view name);

}  // namespace sss
