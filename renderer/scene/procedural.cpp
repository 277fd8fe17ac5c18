// Procedural non-skin geometry: a latitude/longitude UV sphere with analytic normals, and the
// Utah teapot parsed from the npm package `teapot` (teapot.js, two JSON arrays), welded smooth
// normals, normalised to the unit sphere and oriented so counter-clockwise faces point outward.
#include "scene/procedural.h"

#include <cmath>
#include <glm/gtc/constants.hpp>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "scene/assets.h"

namespace sss {
namespace embedded {
std::string_view teapot_js();  // generated at build time from teapot.js (cmake/embed.cmake)
}

namespace {

// Returns the JSON array assigned to `exports.<name>` in `js`, located by bracket matching.
// teapot.js is generated data (numbers and brackets only), so no string or comment handling is
// needed; anything else simply fails to parse as JSON afterwards.
nlohmann::json extractArray(std::string_view js, std::string_view name) {
  const std::string key = "exports." + std::string(name);
  const size_t at = js.find(key);
  if (at == std::string_view::npos) throw AssetError("teapot.js: no '" + key + "'");
  size_t i = at + key.size();
  while (i < js.size() && (js[i] == ' ' || js[i] == '\t' || js[i] == '\n' || js[i] == '\r')) ++i;
  if (i >= js.size() || js[i] != '=') throw AssetError("teapot.js: expected '=' after " + key);
  const size_t open = js.find('[', i);
  if (open == std::string_view::npos) throw AssetError("teapot.js: no array after " + key);
  int depth = 0;
  size_t close = open;
  for (; close < js.size(); ++close) {
    if (js[close] == '[') {
      ++depth;
    } else if (js[close] == ']' && --depth == 0) {
      break;
    }
  }
  if (depth != 0) throw AssetError("teapot.js: unterminated array for " + key);
  try {
    return nlohmann::json::parse(js.substr(open, close - open + 1));
  } catch (const nlohmann::json::exception& e) {
    throw AssetError("teapot.js: " + key + " is not a valid array: " + e.what());
  }
}

// Signed, area-weighted vote of the faces: positive when counter-clockwise faces point away
// from the origin. Used to decide whether a mesh's winding must be reversed.
double outwardVote(const MeshData& mesh) {
  double vote = 0.0;
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const glm::dvec3 a = mesh.vertices[mesh.indices[t]].position;
    const glm::dvec3 b = mesh.vertices[mesh.indices[t + 1]].position;
    const glm::dvec3 c = mesh.vertices[mesh.indices[t + 2]].position;
    const glm::dvec3 n = glm::cross(b - a, c - a);  // length = 2 * area
    const glm::dvec3 centroid = (a + b + c) / 3.0;
    const double len = glm::length(centroid);
    if (len > 0.0) vote += glm::dot(n, centroid / len);
  }
  return vote;
}

}  // namespace

MeshData makeUvSphere(uint32_t segments, uint32_t rings) {
  if (segments < 3 || rings < 2) {
    throw std::invalid_argument("makeUvSphere: need segments >= 3 and rings >= 2");
  }
  if (uint64_t(segments + 1) * (rings + 1) > (uint64_t(1) << 31)) {
    throw std::invalid_argument("makeUvSphere: too many vertices");
  }
  // Layout: a row of `segments` top-pole copies, rings - 1 latitude rows of segments + 1
  // vertices (the last one repeats the u = 0 seam at u = 1), then `segments` bottom-pole copies.
  // Every vertex thus has one unambiguous UV, and every vertex is used by a triangle.
  MeshData mesh;
  const uint32_t cols = segments + 1;
  mesh.vertices.reserve(2 * size_t(segments) + size_t(cols) * (rings - 1));
  auto addVertex = [&](glm::dvec3 p, double u, double v) {
    Vertex vert{};
    vert.position = glm::vec3(p);
    vert.normal = glm::vec3(p);  // unit sphere: the normal is the position
    vert.uv = glm::vec2(float(u), float(v));
    mesh.vertices.push_back(vert);
  };
  // Pole copies sit at the middle of their column, so each pole triangle samples the texture
  // symmetrically.
  for (uint32_t s = 0; s < segments; ++s) addVertex({0, 1, 0}, (s + 0.5) / segments, 0.0);
  for (uint32_t r = 1; r < rings; ++r) {
    const double theta = glm::pi<double>() * r / rings;  // from +Y (v = 0, top of the texture)
    for (uint32_t s = 0; s <= segments; ++s) {
      // The seam column reuses phi = 0 exactly, so its positions are bit-identical to column 0
      // (sin(2 pi) is not exactly 0 in floating point) and welding finds them.
      const double phi = s == segments ? 0.0 : 2.0 * glm::pi<double>() * s / segments;
      addVertex({std::sin(theta) * std::sin(phi), std::cos(theta), std::sin(theta) * std::cos(phi)},
                double(s) / segments, double(r) / rings);
    }
  }
  for (uint32_t s = 0; s < segments; ++s) addVertex({0, -1, 0}, (s + 0.5) / segments, 1.0);

  const uint32_t bottom = segments + (rings - 1) * cols;
  auto ring = [&](uint32_t r, uint32_t s) { return segments + (r - 1) * cols + s; };  // r >= 1
  // Seen from outside, phi grows to the right and theta downwards; each cell (top-left a,
  // bottom-left b, bottom-right c, top-right d) becomes (a, b, c) and (a, c, d), which are
  // counter-clockwise. Pole cells have a single triangle.
  for (uint32_t s = 0; s < segments; ++s) {
    mesh.indices.insert(mesh.indices.end(), {s, ring(1, s), ring(1, s + 1)});
  }
  for (uint32_t r = 1; r + 1 < rings; ++r) {
    for (uint32_t s = 0; s < segments; ++s) {
      const uint32_t a = ring(r, s), b = ring(r + 1, s), c = ring(r + 1, s + 1), d = ring(r, s + 1);
      mesh.indices.insert(mesh.indices.end(), {a, b, c, a, c, d});
    }
  }
  for (uint32_t s = 0; s < segments; ++s) {
    mesh.indices.insert(mesh.indices.end(),
                        {ring(rings - 1, s), bottom + s, ring(rings - 1, s + 1)});
  }
  computeTangents(mesh);
  computeBounds(mesh);
  return mesh;
}

MeshData parseTeapotJs(std::string_view js) {
  const nlohmann::json positions = extractArray(js, "positions");
  const nlohmann::json cells = extractArray(js, "cells");
  if (!positions.is_array() || positions.empty()) throw AssetError("teapot.js: no positions");
  if (!cells.is_array() || cells.empty()) throw AssetError("teapot.js: no cells");

  MeshData mesh;
  mesh.vertices.reserve(positions.size());
  for (size_t i = 0; i < positions.size(); ++i) {
    const nlohmann::json& p = positions[i];
    if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number() ||
        !p[2].is_number()) {
      throw AssetError("teapot.js: position " + std::to_string(i) + " is not [x,y,z]");
    }
    Vertex v{};
    v.position = glm::vec3(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
    if (!std::isfinite(v.position.x) || !std::isfinite(v.position.y) ||
        !std::isfinite(v.position.z)) {
      throw AssetError("teapot.js: position " + std::to_string(i) + " is not finite");
    }
    mesh.vertices.push_back(v);
  }
  mesh.indices.reserve(cells.size() * 3);
  for (size_t i = 0; i < cells.size(); ++i) {
    const nlohmann::json& c = cells[i];
    if (!c.is_array() || c.size() != 3) {
      throw AssetError("teapot.js: cell " + std::to_string(i) + " is not [a,b,c]");
    }
    uint32_t tri[3];
    for (int k = 0; k < 3; ++k) {
      if (!c[k].is_number_integer() || c[k].get<int64_t>() < 0 ||
          c[k].get<int64_t>() >= static_cast<int64_t>(mesh.vertices.size())) {
        throw AssetError("teapot.js: cell " + std::to_string(i) + " has an invalid index " +
                         c[k].dump());
      }
      tri[k] = static_cast<uint32_t>(c[k].get<int64_t>());
    }
    // A cell that repeats a vertex has no area and no orientation; drop it. (The package has
    // none, but the parser should not pass such cells on to the renderer.)
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) continue;
    mesh.indices.insert(mesh.indices.end(), {tri[0], tri[1], tri[2]});
  }
  if (mesh.indices.empty()) throw AssetError("teapot.js: every cell is degenerate");

  // Centre the bounding box on the origin and scale so the farthest vertex is at radius 1:
  // the teapot then drops into the same camera framing as the unit sphere.
  computeBounds(mesh);
  const glm::vec3 centre = 0.5f * (mesh.boundsMin + mesh.boundsMax);
  float radius = 0.0f;
  for (Vertex& v : mesh.vertices) {
    v.position -= centre;
    radius = std::max(radius, glm::length(v.position));
  }
  if (!(radius > 0.0f)) throw AssetError("teapot.js: all positions coincide");
  for (Vertex& v : mesh.vertices) v.position /= radius;

  // Whatever winding the package uses, make counter-clockwise faces point outward, judged by
  // the area-weighted majority (the handle and spout have faces that locally face the body).
  if (outwardVote(mesh) < 0.0) {
    for (size_t t = 0; t < mesh.indices.size(); t += 3) {
      std::swap(mesh.indices[t + 1], mesh.indices[t + 2]);
    }
  }
  computeSmoothNormals(mesh);
  computeBounds(mesh);

  // The package has no UVs. A cylindrical projection (u = azimuth about the vertical axis,
  // v = height, 0 at the top) gives a usable mapping; its tangent is set analytically to the
  // azimuthal direction dP/du, because Lengyel's method would be wrong on faces that straddle
  // the u = 0/1 wrap.
  const float height = mesh.boundsMax.y - mesh.boundsMin.y;
  for (Vertex& v : mesh.vertices) {
    const glm::vec3 p = v.position;
    const float u = std::atan2(p.z, p.x) / (2.0f * glm::pi<float>()) + 0.5f;
    const float vv = height > 0.0f ? (mesh.boundsMax.y - p.y) / height : 0.0f;
    v.uv = glm::vec2(u, vv);
    // d/du of (cos(phi), sin(phi)) with phi = atan2(z, x) is (-sin, cos) = (-z, x) direction.
    glm::vec3 dPdu(-p.z, 0.0f, p.x);
    glm::vec3 t = dPdu - v.normal * glm::dot(v.normal, dPdu);
    float len = glm::length(t);
    if (!(len > 1e-6f)) {
      // On the vertical axis (knob top, bottom centre) the azimuth is undefined: any tangent
      // in the surface plane will do.
      t = glm::cross(v.normal, glm::vec3(1, 0, 0));
      len = glm::length(t);
      if (!(len > 1e-6f)) {
        t = glm::cross(v.normal, glm::vec3(0, 0, 1));
        len = glm::length(t);
      }
    }
    t /= len;
    // v grows downwards (dP/dv ~ -Y); w makes w * cross(N, T) agree with it.
    const float w = glm::dot(glm::cross(v.normal, t), glm::vec3(0, -1, 0)) < 0.0f ? -1.0f : 1.0f;
    v.tangent = glm::vec4(t, w);
  }
  return mesh;
}

MeshData makeTeapot() { return parseTeapotJs(embedded::teapot_js()); }

}  // namespace sss
