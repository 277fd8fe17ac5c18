// Mesh post-processing on the CPU: axis-aligned bounds, area-weighted smooth normals that are
// shared across UV seams (vertices are welded by exact position), and per-vertex tangents by
// Lengyel's method ("Computing Tangent Space Basis Vectors for an Arbitrary Mesh", 2001; face
// directions area-weighted) with Gram-Schmidt orthogonalisation and a handedness sign in w.
#include "scene/mesh.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <unordered_map>

namespace sss {
namespace {

// Exact-bit key of a position. Seams in scanned and exported meshes duplicate a vertex with the
// same float position but a different UV, so exact equality is the right weld criterion: it
// never merges vertices that are merely close (which would smooth over real creases).
struct PositionKey {
  uint32_t bits[3];
  bool operator==(const PositionKey& o) const {
    return bits[0] == o.bits[0] && bits[1] == o.bits[1] && bits[2] == o.bits[2];
  }
};

struct PositionKeyHash {
  size_t operator()(const PositionKey& k) const {
    uint64_t h = 1469598103934665603ull;  // FNV-1a over the three words
    for (uint32_t b : k.bits) {
      h ^= b;
      h *= 1099511628211ull;
    }
    return static_cast<size_t>(h);
  }
};

PositionKey keyOf(glm::vec3 p) {
  // +0.0 and -0.0 compare equal as floats but differ in bits; fold them together.
  for (int i = 0; i < 3; ++i) {
    if (p[i] == 0.0f) p[i] = 0.0f;
  }
  PositionKey k;
  std::memcpy(k.bits, &p, sizeof(k.bits));
  return k;
}

// Any unit vector orthogonal to n (n need not be normalised; falls back to +X for n = 0).
glm::vec3 anyOrthogonal(glm::vec3 n) {
  // Cross with the axis least aligned with n for the best-conditioned result.
  const glm::vec3 a = glm::abs(n);
  const glm::vec3 axis = (a.x <= a.y && a.x <= a.z) ? glm::vec3(1, 0, 0)
                         : (a.y <= a.z)             ? glm::vec3(0, 1, 0)
                                                    : glm::vec3(0, 0, 1);
  const glm::vec3 t = glm::cross(n, axis);
  const float len = glm::length(t);
  return len > 0.0f ? t / len : glm::vec3(1, 0, 0);
}

bool validTriangle(const MeshData& mesh, size_t t) {
  const size_t n = mesh.vertices.size();
  return mesh.indices[t] < n && mesh.indices[t + 1] < n && mesh.indices[t + 2] < n;
}

}  // namespace

void computeBounds(MeshData& mesh) {
  if (mesh.vertices.empty()) {
    mesh.boundsMin = mesh.boundsMax = glm::vec3(0.0f);
    return;
  }
  glm::vec3 lo(std::numeric_limits<float>::max());
  glm::vec3 hi(std::numeric_limits<float>::lowest());
  for (const Vertex& v : mesh.vertices) {
    lo = glm::min(lo, v.position);
    hi = glm::max(hi, v.position);
  }
  mesh.boundsMin = lo;
  mesh.boundsMax = hi;
}

void computeSmoothNormals(MeshData& mesh) {
  const size_t count = mesh.vertices.size();
  // Weld: every vertex maps to the first vertex with the same position ("group").
  std::vector<uint32_t> group(count);
  {
    std::unordered_map<PositionKey, uint32_t, PositionKeyHash> first;
    first.reserve(count);
    for (size_t i = 0; i < count; ++i) {
      auto [it, inserted] =
          first.try_emplace(keyOf(mesh.vertices[i].position), static_cast<uint32_t>(i));
      group[i] = it->second;
    }
  }

  // The unnormalised face normal cross(e1, e2) has length 2 * area, so summing it weights each
  // face by its area: large faces dominate, slivers from the scan barely matter.
  std::vector<glm::dvec3> sum(count, glm::dvec3(0.0));
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    if (!validTriangle(mesh, t)) continue;
    const uint32_t i0 = mesh.indices[t], i1 = mesh.indices[t + 1], i2 = mesh.indices[t + 2];
    const glm::dvec3 p0 = mesh.vertices[i0].position;
    const glm::dvec3 p1 = mesh.vertices[i1].position;
    const glm::dvec3 p2 = mesh.vertices[i2].position;
    const glm::dvec3 fn = glm::cross(p1 - p0, p2 - p0);
    sum[group[i0]] += fn;
    sum[group[i1]] += fn;
    sum[group[i2]] += fn;
  }

  for (size_t i = 0; i < count; ++i) {
    const glm::dvec3 n = sum[group[i]];
    const double len = glm::length(n);
    // A vertex used by no (or only degenerate) faces keeps a unit normal of some sort rather
    // than NaN; keep its previous normal when that one is usable.
    if (len > 0.0 && std::isfinite(len)) {
      mesh.vertices[i].normal = glm::vec3(n / len);
    } else {
      const float old = glm::length(mesh.vertices[i].normal);
      mesh.vertices[i].normal =
          (old > 0.0f && std::isfinite(old)) ? mesh.vertices[i].normal / old : glm::vec3(0, 0, 1);
    }
  }
}

void computeTangents(MeshData& mesh) {
  const size_t count = mesh.vertices.size();
  std::vector<glm::dvec3> tan1(count, glm::dvec3(0.0));  // sum of dP/du
  std::vector<glm::dvec3> tan2(count, glm::dvec3(0.0));  // sum of dP/dv

  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    if (!validTriangle(mesh, t)) continue;
    const uint32_t i0 = mesh.indices[t], i1 = mesh.indices[t + 1], i2 = mesh.indices[t + 2];
    const Vertex& v0 = mesh.vertices[i0];
    const Vertex& v1 = mesh.vertices[i1];
    const Vertex& v2 = mesh.vertices[i2];
    const glm::dvec3 e1 = glm::dvec3(v1.position) - glm::dvec3(v0.position);
    const glm::dvec3 e2 = glm::dvec3(v2.position) - glm::dvec3(v0.position);
    const glm::dvec2 d1 = glm::dvec2(v1.uv) - glm::dvec2(v0.uv);
    const glm::dvec2 d2 = glm::dvec2(v2.uv) - glm::dvec2(v0.uv);
    const double det = d1.x * d2.y - d2.x * d1.y;
    // Degenerate UV mapping (all three UVs collinear): the triangle says nothing about the
    // tangent direction, so it contributes nothing instead of an arbitrary huge vector.
    if (std::abs(det) < 1e-20 || !std::isfinite(det)) continue;
    // Lengyel's per-face solution of [e1 e2] = [dP/du dP/dv] * [d1 d2].
    const double r = 1.0 / det;
    const glm::dvec3 sdir = (e1 * d2.y - e2 * d1.y) * r;
    const glm::dvec3 tdir = (e2 * d1.x - e1 * d2.x) * r;
    // Lengyel sums the raw vectors, whose length grows as 1/det: a sliver with a nearly
    // singular UV map would then outweigh all its neighbours. Summing unit directions weighted
    // by geometric area (as the normals are) keeps the same directions on well-mapped faces.
    const double area = glm::length(glm::cross(e1, e2));
    const double su = glm::length(sdir), sv = glm::length(tdir);
    if (!(su > 0.0) || !(sv > 0.0) || !std::isfinite(su) || !std::isfinite(sv)) continue;
    const glm::dvec3 ws = sdir / su * area, wt = tdir / sv * area;
    tan1[i0] += ws;
    tan1[i1] += ws;
    tan1[i2] += ws;
    tan2[i0] += wt;
    tan2[i1] += wt;
    tan2[i2] += wt;
  }

  for (size_t i = 0; i < count; ++i) {
    Vertex& v = mesh.vertices[i];
    glm::dvec3 n = v.normal;
    const double nlen = glm::length(n);
    n = (nlen > 0.0 && std::isfinite(nlen)) ? n / nlen : glm::dvec3(0, 0, 1);

    // Gram-Schmidt: remove the normal component so the frame is orthonormal.
    glm::dvec3 t = tan1[i] - n * glm::dot(n, tan1[i]);
    double tlen = glm::length(t);
    if (!(tlen > 1e-12) || !std::isfinite(tlen)) {
      // No usable UV gradient at this vertex (degenerate or missing UVs, or dP/du parallel to
      // the normal). Try dP/dv rotated into a tangent, else any direction in the tangent plane:
      // the normal map is meaningless here anyway, but the frame must stay orthonormal.
      const glm::dvec3 b = tan2[i] - n * glm::dot(n, tan2[i]);
      const double blen = glm::length(b);
      if (blen > 1e-12 && std::isfinite(blen)) {
        t = glm::cross(b / blen, n);  // so that cross(n, t) = b: right-handed, w = +1
      } else {
        t = glm::dvec3(anyOrthogonal(glm::vec3(n)));
      }
      tlen = glm::length(t);
    }
    t /= tlen;

    // Handedness: +1 when (T, cross(N, T)) agrees with (dP/du, dP/dv), -1 for mirrored UVs.
    // Shaders rebuild the bitangent as w * cross(N, T) (MikkTSpace convention).
    const double w = glm::dot(glm::cross(n, t), tan2[i]) < 0.0 ? -1.0 : 1.0;
    v.tangent = glm::vec4(glm::vec3(t), static_cast<float>(w));
  }
}


ImageData flipRows(ImageData image) {
  const size_t row = size_t(image.width) * 4;
  for (uint32_t y = 0; y < image.height / 2; ++y)
    std::swap_ranges(image.rgba.begin() + y * row, image.rgba.begin() + (y + 1) * row,
                     image.rgba.begin() + (image.height - 1 - y) * row);
  return image;
}

}  // namespace sss
