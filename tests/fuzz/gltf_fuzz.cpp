// Fuzz target: the glTF binary loader (renderer/scene/gltf_loader.h) on arbitrary bytes. Any
// problem must be an AssetError; a mesh that loads must be usable: indices in range, a whole
// number of triangles, finite vertices inside the bounds.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "scene/assets.h"
#include "scene/gltf_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  sss::MeshData mesh;
  try {
    mesh = sss::loadGltfMeshFromMemory(
        std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.glb");
  } catch (const sss::AssetError&) {
    return 0;
  }
  if (mesh.indices.empty() || mesh.indices.size() % 3 != 0) std::abort();
  for (uint32_t i : mesh.indices)
    if (i >= mesh.vertices.size()) std::abort();
  for (const sss::Vertex& v : mesh.vertices) {
    for (int c = 0; c < 3; ++c) {
      if (!std::isfinite(v.position[c]) || !std::isfinite(v.normal[c])) std::abort();
      if (v.position[c] < mesh.boundsMin[c] || v.position[c] > mesh.boundsMax[c]) std::abort();
    }
  }
  return 0;
}
