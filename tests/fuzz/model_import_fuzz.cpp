// Fuzz target: the whole model import of an upload (renderer/scene/model_import.h): container,
// JSON preflight, tinygltf's parse, accessors and Draco, node transforms, materials, image
// limits and decoding, normals and tangents. Any problem must be a ModelImportError; a model
// that imports must be usable: indices in range, finite vertices inside the bounds, material
// and image references in range, decoded pixels of the size the image says.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "scene/model_import.h"

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

void checkTexture(const std::optional<sss::TextureRef>& t, const sss::ModelData& m) {
  if (t) check(t->image < m.images.size());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // Small limits keep each input within the fuzzer's time and memory bounds.
  sss::ImportLimits limits;
  limits.maxTriangles = 200'000;
  limits.maxTextureSide = 1024;
  limits.maxTextureBytes = 16u << 20;
  sss::ModelData m;
  try {
    m = sss::importModel(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.glb", limits);
  } catch (const sss::ModelImportError&) {
    return 0;
  }
  check(!m.primitives.empty() && m.triangleCount > 0 && m.triangleCount <= limits.maxTriangles);
  for (const sss::ModelPrimitive& p : m.primitives) {
    check(p.material < m.materials.size());
    check(!p.mesh.indices.empty() && p.mesh.indices.size() % 3 == 0);
    for (uint32_t i : p.mesh.indices) check(i < p.mesh.vertices.size());
    for (const sss::Vertex& v : p.mesh.vertices)
      for (int c = 0; c < 3; ++c) {
        check(std::isfinite(v.position[c]) && std::isfinite(v.normal[c]) && std::isfinite(v.tangent[c]));
        check(v.position[c] >= p.mesh.boundsMin[c] && v.position[c] <= p.mesh.boundsMax[c]);
        check(v.position[c] >= m.boundsMin[c] && v.position[c] <= m.boundsMax[c]);
      }
  }
  for (const sss::ModelMaterial& mat : m.materials) {
    checkTexture(mat.baseColorTexture, m);
    checkTexture(mat.normalTexture, m);
    checkTexture(mat.occlusionTexture, m);
    checkTexture(mat.metallicRoughnessTexture, m);
  }
  for (const sss::ModelImage& image : m.images) {
    check(image.pixels.width <= limits.maxTextureSide && image.pixels.height <= limits.maxTextureSide);
    check(image.pixels.rgba.size() == size_t(image.pixels.width) * image.pixels.height * 4);
  }
  check(std::isfinite(m.suggestedScale()) && m.suggestedScale() > 0.0);
  return 0;
}
