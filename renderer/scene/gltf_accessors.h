// Reading glTF accessors from untrusted files: every index, range and stride is checked (in
// 64-bit arithmetic) before a byte is read, and values must be finite.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "scene/gltf_document.h"

namespace sss::gltf {

// `components` floats per element (type VEC2 = 2 ...): float, or an 8/16-bit integer type
// (normalised when the accessor says so), as glTF core and KHR_mesh_quantization allow.
// `label` names the attribute in messages ("mesh 0 primitive 1: POSITION"); more than
// `maxElements` elements is a limit error (`limitText` says which limit and flag).
std::vector<float> readFloatAccessor(const tinygltf::Model& model, int index, int components,
                                     const std::string& label, uint64_t maxElements,
                                     const std::string& limitText, const ImportContext& ctx);

// SCALAR unsigned byte, short or int indices, each below `vertexCount`.
std::vector<uint32_t> readIndexAccessor(const tinygltf::Model& model, int index, size_t vertexCount,
                                        const std::string& label, uint64_t maxElements,
                                        const std::string& limitText, const ImportContext& ctx);

// The element count of accessor `index` (checked to exist), for Draco primitives whose
// accessors have no buffer view.
uint64_t accessorCount(const tinygltf::Model& model, int index, const std::string& label,
                       const ImportContext& ctx);

}  // namespace sss::gltf

namespace sss::gltf {

// The vertex streams of one primitive as read from the file, before transforms. Empty
// normals / texcoords / tangents: the attribute is absent.
struct PrimitiveArrays {
  std::vector<float> positions;  // 3 per vertex
  std::vector<float> normals;    // 3 per vertex
  std::vector<float> texcoords;  // 2 per vertex (TEXCOORD_0)
  std::vector<float> tangents;   // 4 per vertex
  std::vector<uint32_t> indices;
  bool indexed = false;
  size_t vertexCount() const { return positions.size() / 3; }
};

}  // namespace sss::gltf
