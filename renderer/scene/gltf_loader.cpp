// glTF 2.0 binary loading (tinygltf): walks the default scene's node trees, applies each node's
// TRS or matrix transform (normals by the inverse transpose, winding flipped under mirroring),
// and gathers POSITION / NORMAL / TEXCOORD_0 of triangle primitives into one indexed mesh.
// The input is untrusted (a fuzz target feeds it): every index, accessor and buffer range is
// checked before it is read, and any failure is an AssetError, never undefined behaviour.
#include "scene/gltf_loader.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <limits>
#include <string>
#include <vector>

#include "scene/assets.h"

namespace sss {
namespace {

// Every error names the file (the caller's `name`) first.
class Context {
 public:
  Context(const tinygltf::Model& model, std::string_view name) : model(model), name_(name) {}
  [[noreturn]] void fail(const std::string& what) const { throw AssetError(name_ + ": " + what); }
  const tinygltf::Model& model;

 private:
  std::string name_;
};

// Filesystem callbacks that refuse everything: a .glb we load must be self-contained. This keeps
// a crafted file from making us read arbitrary paths named in buffer or image URIs.
bool noFileExists(const std::string&, void*) { return false; }
std::string noExpand(const std::string& path, void*) { return path; }
bool noRead(std::vector<unsigned char>*, std::string* err, const std::string& path, void*) {
  if (err) *err = "external resource '" + path + "' not allowed (only self-contained .glb)";
  return false;
}
bool noWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err = "writing is not supported";
  return false;
}

// Textures are loaded from the asset folder separately (loadImage); skipping image decoding here
// saves time and keeps stb_image's decoder away from untrusted embedded images.
bool skipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int,
               const unsigned char*, int, void*) {
  return true;
}

// Deepest JSON nesting accepted. Real glTF documents nest about ten levels; tinygltf converts
// "extras" recursively, so a crafted file nesting arrays many thousands deep overflows the stack
// inside the library before we see anything. We measure the depth first and refuse such files.
constexpr int kMaxJsonDepth = 100;

// Output limits, far above any mesh a real-time renderer draws (the head has 9279 vertices).
constexpr size_t kMaxVertices = size_t(1) << 22;
constexpr size_t kMaxIndices = size_t(1) << 25;

// Nesting depth of the JSON text (brackets inside strings do not count).
int jsonDepth(std::string_view json) {
  int depth = 0, maxDepth = 0;
  bool inString = false;
  for (size_t i = 0; i < json.size(); ++i) {
    const char c = json[i];
    if (inString) {
      if (c == '\\') {
        ++i;  // skip the escaped character
      } else if (c == '"') {
        inString = false;
      }
    } else if (c == '"') {
      inString = true;
    } else if (c == '[' || c == '{') {
      maxDepth = std::max(maxDepth, ++depth);
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return maxDepth;
}

// The JSON chunk of a .glb, as far as the header describes it within `bytes` (empty when the
// header is too short; tinygltf then reports the problem itself).
std::string_view glbJsonChunk(std::string_view bytes) {
  if (bytes.size() < 20) return {};
  uint32_t length = 0;
  std::memcpy(&length, bytes.data() + 12, 4);
  return bytes.substr(20, std::min<size_t>(length, bytes.size() - 20));
}

// Reads an accessor of `components` floats per element into a flat array, after checking that
// the whole strided range lies inside its buffer view and the view inside its buffer.
std::vector<float> readFloatAccessor(const Context& ctx, int index, int type, int components,
                                     const char* what) {
  const tinygltf::Model& m = ctx.model;
  if (index < 0 || static_cast<size_t>(index) >= m.accessors.size()) {
    ctx.fail(std::string(what) + " accessor index " + std::to_string(index) + " out of range");
  }
  const tinygltf::Accessor& acc = m.accessors[static_cast<size_t>(index)];
  const std::string label = std::string(what) + " (accessor " + std::to_string(index) + ")";
  if (acc.sparse.isSparse) ctx.fail(label + ": sparse accessors are not supported");
  if (acc.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT || acc.type != type) {
    ctx.fail(label + ": expected float VEC" + std::to_string(components));
  }
  if (acc.count == 0) ctx.fail(label + ": no elements");
  if (acc.bufferView < 0 || static_cast<size_t>(acc.bufferView) >= m.bufferViews.size()) {
    ctx.fail(label + ": buffer view " + std::to_string(acc.bufferView) + " out of range");
  }
  const tinygltf::BufferView& view = m.bufferViews[static_cast<size_t>(acc.bufferView)];
  if (view.buffer < 0 || static_cast<size_t>(view.buffer) >= m.buffers.size()) {
    ctx.fail(label + ": buffer " + std::to_string(view.buffer) + " out of range");
  }
  const tinygltf::Buffer& buffer = m.buffers[static_cast<size_t>(view.buffer)];

  const uint64_t elemSize = uint64_t(components) * sizeof(float);
  const uint64_t stride = view.byteStride != 0 ? uint64_t(view.byteStride) : elemSize;
  if (stride < elemSize) ctx.fail(label + ": byteStride smaller than an element");
  // All arithmetic in 64 bits with explicit limits: the counts and offsets are attacker-chosen.
  constexpr uint64_t kLimit = uint64_t(1) << 40;
  if (acc.count > kLimit || stride > kLimit || acc.byteOffset > kLimit ||
      view.byteOffset > kLimit || view.byteLength > kLimit) {
    ctx.fail(label + ": size out of range");
  }
  const uint64_t span = acc.byteOffset + stride * (uint64_t(acc.count) - 1) + elemSize;
  if (span > view.byteLength) ctx.fail(label + ": reads past the end of its buffer view");
  if (view.byteOffset + view.byteLength > buffer.data.size()) {
    ctx.fail(label + ": buffer view lies outside its buffer");
  }

  std::vector<float> out(size_t(acc.count) * size_t(components));
  const unsigned char* base = buffer.data.data() + view.byteOffset + acc.byteOffset;
  for (size_t i = 0; i < acc.count; ++i) {
    // memcpy: the data need not be aligned for float in a malformed file.
    std::memcpy(&out[i * size_t(components)], base + i * stride, size_t(elemSize));
  }
  for (float f : out) {
    if (!std::isfinite(f)) ctx.fail(label + ": non-finite value");
  }
  return out;
}

std::vector<uint32_t> readIndexAccessor(const Context& ctx, int index, size_t vertexCount) {
  const tinygltf::Model& m = ctx.model;
  if (index < 0 || static_cast<size_t>(index) >= m.accessors.size()) {
    ctx.fail("indices accessor index " + std::to_string(index) + " out of range");
  }
  const tinygltf::Accessor& acc = m.accessors[static_cast<size_t>(index)];
  const std::string label = "indices (accessor " + std::to_string(index) + ")";
  if (acc.sparse.isSparse) ctx.fail(label + ": sparse accessors are not supported");
  if (acc.type != TINYGLTF_TYPE_SCALAR) ctx.fail(label + ": expected SCALAR");
  uint64_t compSize = 0;
  switch (acc.componentType) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      compSize = 1;
      break;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      compSize = 2;
      break;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      compSize = 4;
      break;
    default:
      ctx.fail(label + ": component type must be unsigned byte, short or int");
  }
  if (acc.count == 0 || acc.count % 3 != 0) {
    ctx.fail(label + ": count " + std::to_string(acc.count) + " is not a positive multiple of 3");
  }
  if (acc.bufferView < 0 || static_cast<size_t>(acc.bufferView) >= m.bufferViews.size()) {
    ctx.fail(label + ": buffer view " + std::to_string(acc.bufferView) + " out of range");
  }
  const tinygltf::BufferView& view = m.bufferViews[static_cast<size_t>(acc.bufferView)];
  if (view.buffer < 0 || static_cast<size_t>(view.buffer) >= m.buffers.size()) {
    ctx.fail(label + ": buffer " + std::to_string(view.buffer) + " out of range");
  }
  const tinygltf::Buffer& buffer = m.buffers[static_cast<size_t>(view.buffer)];
  // Index views are tightly packed by the spec; accept a stride anyway, as for attributes.
  const uint64_t stride = view.byteStride != 0 ? uint64_t(view.byteStride) : compSize;
  if (stride < compSize) ctx.fail(label + ": byteStride smaller than an element");
  constexpr uint64_t kLimit = uint64_t(1) << 40;
  if (acc.count > kLimit || stride > kLimit || acc.byteOffset > kLimit ||
      view.byteOffset > kLimit || view.byteLength > kLimit) {
    ctx.fail(label + ": size out of range");
  }
  const uint64_t span = acc.byteOffset + stride * (uint64_t(acc.count) - 1) + compSize;
  if (span > view.byteLength) ctx.fail(label + ": reads past the end of its buffer view");
  if (view.byteOffset + view.byteLength > buffer.data.size()) {
    ctx.fail(label + ": buffer view lies outside its buffer");
  }

  std::vector<uint32_t> out(acc.count);
  const unsigned char* base = buffer.data.data() + view.byteOffset + acc.byteOffset;
  for (size_t i = 0; i < acc.count; ++i) {
    const unsigned char* p = base + i * stride;
    uint32_t v = 0;
    if (compSize == 1) {
      v = p[0];
    } else if (compSize == 2) {
      uint16_t s;
      std::memcpy(&s, p, 2);
      v = s;
    } else {
      std::memcpy(&v, p, 4);
    }
    if (v >= vertexCount) {
      ctx.fail(label + ": index " + std::to_string(v) + " at position " + std::to_string(i) +
               " exceeds vertex count " + std::to_string(vertexCount));
    }
    out[i] = v;
  }
  return out;
}

glm::dmat4 localTransform(const Context& ctx, const tinygltf::Node& node, size_t nodeIndex) {
  const std::string label = "node " + std::to_string(nodeIndex);
  auto finite = [&](const std::vector<double>& v) {
    for (double d : v) {
      if (!std::isfinite(d)) ctx.fail(label + ": non-finite transform");
    }
  };
  if (!node.matrix.empty()) {
    if (node.matrix.size() != 16) ctx.fail(label + ": matrix must have 16 elements");
    finite(node.matrix);
    return glm::make_mat4(node.matrix.data());  // glTF stores column-major, as glm does
  }
  glm::dmat4 t(1.0), r(1.0), s(1.0);
  if (!node.translation.empty()) {
    if (node.translation.size() != 3) ctx.fail(label + ": translation must have 3 elements");
    finite(node.translation);
    t[3] = glm::dvec4(node.translation[0], node.translation[1], node.translation[2], 1.0);
  }
  if (!node.rotation.empty()) {
    if (node.rotation.size() != 4) ctx.fail(label + ": rotation must have 4 elements");
    finite(node.rotation);
    // glTF quaternions are (x, y, z, w); glm's constructor takes w first.
    glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
    const double len = glm::length(q);
    if (!(len > 0.0)) ctx.fail(label + ": zero rotation quaternion");
    r = glm::mat4_cast(q / len);
  }
  if (!node.scale.empty()) {
    if (node.scale.size() != 3) ctx.fail(label + ": scale must have 3 elements");
    finite(node.scale);
    s = glm::scale(glm::dmat4(1.0), glm::dvec3(node.scale[0], node.scale[1], node.scale[2]));
  }
  return t * r * s;  // glTF: T * R * S
}

// Appends one triangle primitive, transformed to world space, to `out`.
void appendPrimitive(const Context& ctx, const tinygltf::Primitive& prim, const glm::dmat4& world,
                     size_t meshIndex, MeshData& out) {
  const std::string label = "mesh " + std::to_string(meshIndex);
  auto attr = [&](const char* key) {
    auto it = prim.attributes.find(key);
    return it == prim.attributes.end() ? -1 : it->second;
  };
  const int posIdx = attr("POSITION");
  const int nrmIdx = attr("NORMAL");
  const int uvIdx = attr("TEXCOORD_0");
  if (posIdx < 0) ctx.fail(label + ": primitive has no POSITION");
  // UVs are required: the skin shading is driven entirely by the albedo and normal maps.
  if (uvIdx < 0) ctx.fail(label + ": primitive has no TEXCOORD_0");

  const std::vector<float> pos = readFloatAccessor(ctx, posIdx, TINYGLTF_TYPE_VEC3, 3, "POSITION");
  const size_t count = pos.size() / 3;
  const std::vector<float> uv = readFloatAccessor(ctx, uvIdx, TINYGLTF_TYPE_VEC2, 2, "TEXCOORD_0");
  if (uv.size() / 2 != count) ctx.fail(label + ": TEXCOORD_0 count differs from POSITION count");
  std::vector<float> nrm;
  if (nrmIdx >= 0) {
    nrm = readFloatAccessor(ctx, nrmIdx, TINYGLTF_TYPE_VEC3, 3, "NORMAL");
    if (nrm.size() / 3 != count) ctx.fail(label + ": NORMAL count differs from POSITION count");
  }

  std::vector<uint32_t> indices;
  if (prim.indices >= 0) {
    indices = readIndexAccessor(ctx, prim.indices, count);
  } else {
    if (count % 3 != 0) ctx.fail(label + ": non-indexed vertex count is not a multiple of 3");
    indices.resize(count);
    for (size_t i = 0; i < count; ++i) indices[i] = static_cast<uint32_t>(i);
  }

  // Node instancing lets a small file reference one big accessor many times; cap the output so
  // a crafted file cannot make us allocate gigabytes.
  if (out.vertices.size() + count > kMaxVertices ||
      out.indices.size() + indices.size() > kMaxIndices) {
    ctx.fail("more than " + std::to_string(kMaxVertices) + " vertices or " +
             std::to_string(kMaxIndices) + " indices in the scene");
  }

  MeshData part;
  part.vertices.resize(count);
  // Normals transform with the inverse transpose so they stay perpendicular under non-uniform
  // scale; a mirroring transform (negative determinant) reverses the triangles' winding.
  const glm::dmat3 linear(world);
  const double det = glm::determinant(linear);
  if (!std::isfinite(det) || std::abs(det) < 1e-300) ctx.fail(label + ": singular node transform");
  const glm::dmat3 normalMatrix = glm::transpose(glm::inverse(linear));
  for (size_t i = 0; i < count; ++i) {
    Vertex& v = part.vertices[i];
    const glm::dvec4 p = world * glm::dvec4(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2], 1.0);
    v.position = glm::vec3(p);
    v.uv = glm::vec2(uv[2 * i], uv[2 * i + 1]);
    if (!nrm.empty()) {
      glm::dvec3 n = normalMatrix * glm::dvec3(nrm[3 * i], nrm[3 * i + 1], nrm[3 * i + 2]);
      const double len = glm::length(n);
      v.normal = (len > 0.0 && std::isfinite(len)) ? glm::vec3(n / len) : glm::vec3(0.0f);
    }
    if (!std::isfinite(v.position.x) || !std::isfinite(v.position.y) ||
        !std::isfinite(v.position.z)) {
      ctx.fail(label + ": vertex position overflows after the node transform");
    }
  }
  if (det < 0.0) {
    for (size_t t = 0; t < indices.size(); t += 3) std::swap(indices[t + 1], indices[t + 2]);
  }
  part.indices = std::move(indices);
  // File normals are kept as authored: the tangent-space normal map was baked against them.
  // Only a primitive without normals gets area-weighted smooth normals; unusable (zero-length)
  // file normals are repaired from the same computation.
  bool needNormals = nrm.empty();
  for (const Vertex& v : part.vertices) needNormals = needNormals || v.normal == glm::vec3(0.0f);
  if (needNormals) {
    std::vector<glm::vec3> authored;
    if (!nrm.empty()) {
      for (const Vertex& v : part.vertices) authored.push_back(v.normal);
    }
    computeSmoothNormals(part);
    for (size_t i = 0; i < authored.size(); ++i) {
      if (authored[i] != glm::vec3(0.0f)) part.vertices[i].normal = authored[i];
    }
  }

  const uint32_t base = static_cast<uint32_t>(out.vertices.size());
  out.vertices.insert(out.vertices.end(), part.vertices.begin(), part.vertices.end());
  out.indices.reserve(out.indices.size() + part.indices.size());
  for (uint32_t i : part.indices) out.indices.push_back(base + i);
}

class SceneWalker {
 public:
  SceneWalker(const Context& ctx, MeshData& out)
      : ctx_(ctx), out_(out), visited_(ctx.model.nodes.size(), false) {}

  void visit(int nodeIndex, const glm::dmat4& parent, int depth) {
    const auto& nodes = ctx_.model.nodes;
    if (nodeIndex < 0 || static_cast<size_t>(nodeIndex) >= nodes.size()) {
      ctx_.fail("node index " + std::to_string(nodeIndex) + " out of range");
    }
    const size_t n = static_cast<size_t>(nodeIndex);
    // glTF requires the node hierarchy to be a set of disjoint trees. Rejecting a second visit
    // catches cycles (which would recurse forever) and shared subtrees alike.
    if (visited_[n]) ctx_.fail("node " + std::to_string(n) + " is reached twice (not a tree)");
    visited_[n] = true;
    if (depth > 256) ctx_.fail("node hierarchy deeper than 256 levels");

    const tinygltf::Node& node = nodes[n];
    const glm::dmat4 world = parent * localTransform(ctx_, node, n);
    if (node.mesh >= 0) {
      if (static_cast<size_t>(node.mesh) >= ctx_.model.meshes.size()) {
        ctx_.fail("node " + std::to_string(n) + ": mesh index " + std::to_string(node.mesh) +
                  " out of range");
      }
      const size_t meshIndex = static_cast<size_t>(node.mesh);
      for (const tinygltf::Primitive& prim : ctx_.model.meshes[meshIndex].primitives) {
        // Points and lines carry no surface to shade; they are skipped, not an error.
        if (prim.mode != TINYGLTF_MODE_TRIANGLES) continue;
        appendPrimitive(ctx_, prim, world, meshIndex, out_);
      }
    }
    for (int child : node.children) visit(child, world, depth + 1);
  }

 private:
  const Context& ctx_;
  MeshData& out_;
  std::vector<bool> visited_;
};

}  // namespace

MeshData loadGltfMeshFromMemory(std::string_view bytes, std::string_view name) {
  const std::string fileName(name);
  if (bytes.size() > std::numeric_limits<unsigned int>::max()) {
    throw AssetError(fileName + ": file too large for glTF binary (4 GiB limit)");
  }

  if (jsonDepth(glbJsonChunk(bytes)) > kMaxJsonDepth) {
    throw AssetError(fileName + ": JSON nested deeper than " + std::to_string(kMaxJsonDepth) +
                     " levels");
  }

  tinygltf::Model model;
  {
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(&skipImage, nullptr);
    loader.SetFsCallbacks(
        tinygltf::FsCallbacks{&noFileExists, &noExpand, &noRead, &noWrite, nullptr});
    std::string err, warn;
    bool ok = false;
    try {
      // "" base dir and the refusing callbacks above: nothing outside `bytes` is ever read.
      ok = loader.LoadBinaryFromMemory(&model, &err, &warn,
                                       reinterpret_cast<const unsigned char*>(bytes.data()),
                                       static_cast<unsigned int>(bytes.size()), "");
    } catch (const std::exception& e) {
      // tinygltf's JSON parser may throw on malformed input; report it like any other error.
      throw AssetError(fileName + ": not a valid glTF binary: " + e.what());
    }
    if (!ok) {
      while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
      throw AssetError(fileName + ": not a valid glTF binary: " +
                       (err.empty() ? std::string("unknown error") : err));
    }
  }

  const Context ctx(model, fileName);
  MeshData mesh;
  SceneWalker walker(ctx, mesh);
  if (!model.scenes.empty()) {
    // The default scene, else scene 0 (the spec leaves the choice to the loader). In the head
    // file scene 0 'AuxScene' holds the mesh; scene 1 only a camera and a lamp.
    int sceneIndex = model.defaultScene >= 0 ? model.defaultScene : 0;
    if (static_cast<size_t>(sceneIndex) >= model.scenes.size()) {
      ctx.fail("default scene " + std::to_string(sceneIndex) + " out of range");
    }
    for (int root : model.scenes[static_cast<size_t>(sceneIndex)].nodes) {
      walker.visit(root, glm::dmat4(1.0), 0);
    }
  } else {
    // No scenes: treat every node that is nobody's child as a root.
    std::vector<bool> isChild(model.nodes.size(), false);
    for (const tinygltf::Node& node : model.nodes) {
      for (int c : node.children) {
        if (c >= 0 && static_cast<size_t>(c) < isChild.size())
          isChild[static_cast<size_t>(c)] = true;
      }
    }
    for (size_t i = 0; i < model.nodes.size(); ++i) {
      if (!isChild[i]) walker.visit(static_cast<int>(i), glm::dmat4(1.0), 0);
    }
  }

  if (mesh.indices.empty()) ctx.fail("the default scene has no triangle mesh");
  computeTangents(mesh);
  computeBounds(mesh);
  return mesh;
}

MeshData loadGltfMesh(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw AssetError("cannot open " + file.string());
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw AssetError("cannot read " + file.string());
  return loadGltfMeshFromMemory(bytes, file.string());
}

}  // namespace sss
