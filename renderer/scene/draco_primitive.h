// KHR_draco_mesh_compression: a primitive whose vertex streams and indices are one Draco
// bitstream in a buffer view (Debian's libdraco decodes it). The glTF accessors of such a
// primitive carry only counts; the decoded streams must match them.
#pragma once

#include <tiny_gltf.h>

#include "scene/gltf_accessors.h"

namespace sss::gltf {

inline constexpr const char* kDracoExtension = "KHR_draco_mesh_compression";

// `extension` is the primitive's KHR_draco_mesh_compression object.
PrimitiveArrays decodeDracoPrimitive(const tinygltf::Model& model, const tinygltf::Primitive& primitive,
                                     const tinygltf::Value& extension, const std::string& label,
                                     uint64_t maxVertices, const std::string& limitText,
                                     const ImportContext& ctx);

}  // namespace sss::gltf
