// CPU-side geometry and image data, as loaded from assets or generated, before upload.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace sss {

// Interleaved vertex as the G-buffer vertex shader reads it (binding 0).
struct Vertex {
  glm::vec3 position;
  glm::vec3 normal;
  glm::vec2 uv;
  glm::vec4 tangent;  // xyz tangent, w = bitangent sign (MikkTSpace convention)
  // How much of the sky the vertex sees past the mesh (scene/occlusion.h), for an environment's
  // occlusion; 1 until baked.
  float occlusion = 1.0f;
};
static_assert(sizeof(Vertex) == 52, "Vertex layout is shared with shaders/gbuffer_vertex.glsl");

struct MeshData {
  std::vector<Vertex> vertices;
  std::vector<uint32_t> indices;  // triangle list, counter-clockwise front faces
  glm::vec3 boundsMin{0.0f};
  glm::vec3 boundsMax{0.0f};
};

// 8-bit RGBA, rows top to bottom, tightly packed.
struct ImageData {
  uint32_t width = 0;
  uint32_t height = 0;
  std::vector<uint8_t> rgba;
  bool operator==(const ImageData&) const = default;
};

// The image upside down (rows reversed): maps authored for three.js's flipY (see renderer.cpp).
ImageData flipRows(ImageData image);

// Recomputes boundsMin/boundsMax from the vertices.
void computeBounds(MeshData& mesh);
// Area-weighted smooth normals; vertices sharing a position get the same normal (so UV seams
// do not show as hard edges).
void computeSmoothNormals(MeshData& mesh);
// Per-vertex tangents from UVs (Lengyel's method, Gram-Schmidt against the normal, w = handedness).
void computeTangents(MeshData& mesh);

}  // namespace sss
