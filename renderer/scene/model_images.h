// The images of a model import: each one's header is read and checked against the limits
// (side length, decoded bytes of all images together) before any is decoded, so a small PNG
// that claims 30000 x 30000 pixels costs a header read. PNG and JPEG only (glTF core).
#pragma once

#include <vector>

#include "scene/gltf_document.h"

namespace sss::gltf {

// One ModelImage per glTF image, in order; pixels stay empty when limits.decodeImages is off.
std::vector<ModelImage> decodeModelImages(const tinygltf::Model& model, const ImportLimits& limits,
                                          const ImportContext& ctx);

}  // namespace sss::gltf
