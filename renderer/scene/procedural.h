// Procedural non-skin geometry: a UV sphere and the Utah teapot (npm package `teapot`,
// public domain, embedded at build time).
#pragma once

#include <string_view>

#include "scene/mesh.h"

namespace sss {

// Unit-radius sphere centred at the origin; `segments` around, `rings` pole to pole.
MeshData makeUvSphere(uint32_t segments = 64, uint32_t rings = 32);

// Parses teapot.js (`exports.positions=[[x,y,z],...]` and `exports.cells=[[a,b,c],...]`),
// computes smooth normals, and centres it at the origin scaled to unit radius.
MeshData parseTeapotJs(std::string_view js);
// The teapot embedded from web_client/node_modules/teapot/teapot.js at build time.
MeshData makeTeapot();

}  // namespace sss
