// importModel (model_import.h): parse (gltf_document), materials, the default scene's node
// trees walked with each node's TRS or matrix applied (normals by the inverse transpose,
// tangents by the matrix, winding and bitangent sign flipped under mirroring), every triangle
// primitive read from its accessors or its Draco bitstream, then the images decoded once the
// geometry has passed its limits.
#include "scene/model_import.h"

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <set>

#include "scene/draco_primitive.h"
#include "scene/gltf_accessors.h"
#include "scene/gltf_document.h"
#include "scene/model_images.h"
#include "scene/occlusion.h"

namespace sss {
namespace {

using gltf::ImportContext;
using gltf::PrimitiveArrays;

// Coordinates beyond this (in file units, after node transforms) are refused: no real model
// needs them, and float precision there is worse than 6 cm.
constexpr double kMaxCoordinate = 1e6;
constexpr size_t kMaxWarnings = 20;
constexpr int kMaxNodeDepth = 256;

void warn(ModelData& out, std::string text) {
  if (out.warnings.size() < kMaxWarnings) out.warnings.push_back(std::move(text));
}

std::string quoted(const std::string& name) { return name.empty() ? "" : " '" + name.substr(0, 64) + "'"; }

// ---- materials ------------------------------------------------------------------------------

TextureWrap wrapOf(int mode) {
  switch (mode) {
    case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE:
      return TextureWrap::ClampToEdge;
    case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT:
      return TextureWrap::MirroredRepeat;
    default:
      return TextureWrap::Repeat;
  }
}

class MaterialReader {
 public:
  MaterialReader(const tinygltf::Model& m, const ImportContext& ctx, ModelData& out)
      : m_(m), ctx_(ctx), out_(out) {}

  ModelMaterial read(size_t index) {
    const tinygltf::Material& g = m_.materials[index];
    label_ = "material " + std::to_string(index) + quoted(g.name);
    ModelMaterial mat;
    mat.name = g.name.empty() ? "material " + std::to_string(index) : g.name;
    const auto& pbr = g.pbrMetallicRoughness;
    if (pbr.baseColorFactor.size() != 4) ctx_.invalid(label_ + ": baseColorFactor must have 4 elements");
    for (int c = 0; c < 4; ++c) mat.baseColorFactor[c] = factor(pbr.baseColorFactor[size_t(c)], "baseColorFactor");
    mat.metallicFactor = factor(pbr.metallicFactor, "metallicFactor");
    mat.roughnessFactor = factor(pbr.roughnessFactor, "roughnessFactor");
    mat.baseColorTexture = texture(pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord,
                                   pbr.baseColorTexture.extensions, "baseColorTexture");
    mat.metallicRoughnessTexture =
        texture(pbr.metallicRoughnessTexture.index, pbr.metallicRoughnessTexture.texCoord,
                pbr.metallicRoughnessTexture.extensions, "metallicRoughnessTexture");
    mat.normalTexture = texture(g.normalTexture.index, g.normalTexture.texCoord,
                                g.normalTexture.extensions, "normalTexture");
    mat.normalScale = float(finite(g.normalTexture.scale, "normalTexture.scale"));
    mat.occlusionTexture = texture(g.occlusionTexture.index, g.occlusionTexture.texCoord,
                                   g.occlusionTexture.extensions, "occlusionTexture");
    mat.occlusionStrength = factor(g.occlusionTexture.strength, "occlusionTexture.strength");
    if (g.alphaMode == "OPAQUE") {
      mat.alphaMode = AlphaMode::Opaque;
    } else if (g.alphaMode == "MASK") {
      mat.alphaMode = AlphaMode::Mask;
    } else if (g.alphaMode == "BLEND") {
      mat.alphaMode = AlphaMode::Blend;
    } else {
      ctx_.invalid(label_ + ": alphaMode '" + g.alphaMode.substr(0, 20) + "' is not OPAQUE, MASK or BLEND");
    }
    mat.alphaCutoff = float(finite(g.alphaCutoff, "alphaCutoff"));
    if (mat.alphaCutoff < 0.0f) ctx_.invalid(label_ + ": alphaCutoff is negative");
    mat.doubleSided = g.doubleSided;
    if (g.extras.IsObject() && g.extras.Has("skin")) {
      const tinygltf::Value& skin = g.extras.Get("skin");
      if (skin.IsBool()) {
        mat.skin = skin.Get<bool>();
      } else {
        warn(out_, label_ + ": extras.skin is not true or false; scene.skin_materials decides");
      }
    }
    return mat;
  }

 private:
  double finite(double v, const char* what) const {
    if (!std::isfinite(v)) ctx_.invalid(label_ + ": " + what + " is not finite");
    return v;
  }
  // Factors are 0..1 in glTF; values outside are clamped, not refused.
  float factor(double v, const char* what) const { return float(std::clamp(finite(v, what), 0.0, 1.0)); }

  std::optional<TextureRef> texture(int index, int texCoord, const tinygltf::ExtensionMap& extensions,
                                    const char* slot) {
    if (index < 0) return std::nullopt;
    if (size_t(index) >= m_.textures.size())
      ctx_.invalid(label_ + ": " + slot + " names texture " + std::to_string(index) + ", out of range (" +
                   std::to_string(m_.textures.size()) + " textures)");
    const tinygltf::Texture& t = m_.textures[size_t(index)];
    if (t.source < 0 || size_t(t.source) >= m_.images.size())
      ctx_.invalid(label_ + ": " + slot + ": texture " + std::to_string(index) + " names image " +
                   std::to_string(t.source) + ", out of range (" + std::to_string(m_.images.size()) + " images)");
    if (texCoord != 0) {
      warn(out_, label_ + ": " + slot + " uses TEXCOORD_" + std::to_string(texCoord) + "; only TEXCOORD_0 is read, the slot is dropped");
      return std::nullopt;
    }
    if (extensions.count("KHR_texture_transform"))
      warn(out_, label_ + ": " + slot + ": KHR_texture_transform is ignored");
    TextureRef ref{uint32_t(t.source)};
    if (t.sampler >= 0) {
      if (size_t(t.sampler) >= m_.samplers.size())
        ctx_.invalid(label_ + ": " + slot + ": sampler " + std::to_string(t.sampler) + " out of range");
      ref.wrapS = wrapOf(m_.samplers[size_t(t.sampler)].wrapS);
      ref.wrapT = wrapOf(m_.samplers[size_t(t.sampler)].wrapT);
    }
    return ref;
  }

  const tinygltf::Model& m_;
  const ImportContext& ctx_;
  ModelData& out_;
  std::string label_;
};

// ---- geometry -------------------------------------------------------------------------------

glm::dmat4 localTransform(const ImportContext& ctx, const tinygltf::Node& node, size_t nodeIndex) {
  const std::string label = "node " + std::to_string(nodeIndex) + quoted(node.name);
  auto finite = [&](const std::vector<double>& v) {
    for (double d : v)
      if (!std::isfinite(d)) ctx.invalid(label + ": non-finite transform");
  };
  if (!node.matrix.empty()) {
    if (node.matrix.size() != 16) ctx.invalid(label + ": matrix must have 16 elements");
    finite(node.matrix);
    return glm::make_mat4(node.matrix.data());  // glTF stores column-major, as glm does
  }
  glm::dmat4 t(1.0), r(1.0), s(1.0);
  if (!node.translation.empty()) {
    if (node.translation.size() != 3) ctx.invalid(label + ": translation must have 3 elements");
    finite(node.translation);
    t[3] = glm::dvec4(node.translation[0], node.translation[1], node.translation[2], 1.0);
  }
  if (!node.rotation.empty()) {
    if (node.rotation.size() != 4) ctx.invalid(label + ": rotation must have 4 elements");
    finite(node.rotation);
    // glTF quaternions are (x, y, z, w); glm's constructor takes w first.
    glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
    const double len = glm::length(q);
    if (!(len > 0.0)) ctx.invalid(label + ": zero rotation quaternion");
    r = glm::mat4_cast(q / len);
  }
  if (!node.scale.empty()) {
    if (node.scale.size() != 3) ctx.invalid(label + ": scale must have 3 elements");
    finite(node.scale);
    s = glm::scale(glm::dmat4(1.0), glm::dvec3(node.scale[0], node.scale[1], node.scale[2]));
  }
  return t * r * s;  // glTF: T * R * S
}

// Triangle lists from strips and fans (glTF 2.0, 3.7.2.1), over explicit or implicit indices.
// A strip or fan of fewer than three vertices has no triangle: empty (refused by the caller).
std::vector<uint32_t> triangulate(int mode, std::vector<uint32_t> in) {
  if (mode == TINYGLTF_MODE_TRIANGLES) return in;
  std::vector<uint32_t> out;
  out.reserve(in.size() < 3 ? 0 : (in.size() - 2) * 3);
  for (size_t i = 0; i + 2 < in.size(); ++i) {
    if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      out.insert(out.end(), {in[i], in[i + 1 + i % 2], in[i + 2 - i % 2]});
    } else {  // fan
      out.insert(out.end(), {in[i + 1], in[i + 2], in[0]});
    }
  }
  return out;
}

class Importer {
 public:
  Importer(const tinygltf::Model& m, const ImportLimits& limits, const ImportContext& ctx, ModelData& out)
      : m_(m), limits_(limits), ctx_(ctx), out_(out), visited_(m.nodes.size(), false) {
    maxVertices_ = limits.maxTriangles > UINT64_MAX / 3 ? UINT64_MAX : limits.maxTriangles * 3;
    triangleLimitText_ = "the limit of " + std::to_string(limits.maxTriangles) +
                         " triangles (--max-model-triangles)";
    vertexLimitText_ = "the limit of " + std::to_string(maxVertices_) +
                       " vertices (3 x --max-model-triangles)";
  }

  void walkDefaultScene() {
    if (!m_.scenes.empty()) {
      // The default scene, else scene 0 (the spec leaves the choice to the loader). In the head
      // file scene 0 'AuxScene' holds the mesh; scene 1 only a camera and a lamp.
      const int sceneIndex = m_.defaultScene >= 0 ? m_.defaultScene : 0;
      if (size_t(sceneIndex) >= m_.scenes.size())
        ctx_.invalid("default scene " + std::to_string(sceneIndex) + " out of range");
      for (int root : m_.scenes[size_t(sceneIndex)].nodes) visit(root, glm::dmat4(1.0), 0);
    } else {
      // No scenes: every node that is nobody's child is a root.
      std::vector<bool> isChild(m_.nodes.size(), false);
      for (const tinygltf::Node& node : m_.nodes)
        for (int c : node.children)
          if (c >= 0 && size_t(c) < isChild.size()) isChild[size_t(c)] = true;
      for (size_t i = 0; i < m_.nodes.size(); ++i)
        if (!isChild[i]) visit(int(i), glm::dmat4(1.0), 0);
    }
  }

  uint32_t meshCount() const { return uint32_t(meshesDrawn_.size()); }

 private:
  void visit(int nodeIndex, const glm::dmat4& parent, int depth) {
    if (nodeIndex < 0 || size_t(nodeIndex) >= m_.nodes.size())
      ctx_.invalid("node index " + std::to_string(nodeIndex) + " out of range");
    const size_t n = size_t(nodeIndex);
    // glTF requires the node hierarchy to be a set of disjoint trees. Refusing a second visit
    // catches cycles (which would recurse forever) and shared subtrees alike.
    if (visited_[n]) ctx_.invalid("node " + std::to_string(n) + " is reached twice (not a tree)");
    visited_[n] = true;
    if (depth > kMaxNodeDepth) ctx_.invalid("node hierarchy deeper than " + std::to_string(kMaxNodeDepth) + " levels");

    const tinygltf::Node& node = m_.nodes[n];
    const glm::dmat4 world = parent * localTransform(ctx_, node, n);
    if (node.mesh >= 0) {
      if (size_t(node.mesh) >= m_.meshes.size())
        ctx_.invalid("node " + std::to_string(n) + ": mesh index " + std::to_string(node.mesh) + " out of range");
      const tinygltf::Mesh& mesh = m_.meshes[size_t(node.mesh)];
      for (size_t p = 0; p < mesh.primitives.size(); ++p)
        appendPrimitive(mesh.primitives[p], world, size_t(node.mesh), p, n);
    }
    for (int child : node.children) visit(child, world, depth + 1);
  }

  PrimitiveArrays readArrays(const tinygltf::Primitive& prim, const std::string& label) {
    const auto draco = prim.extensions.find(gltf::kDracoExtension);
    if (draco != prim.extensions.end())
      return gltf::decodeDracoPrimitive(m_, prim, draco->second, label, maxVertices_, vertexLimitText_, ctx_);
    auto attr = [&](const char* key) {
      auto it = prim.attributes.find(key);
      return it == prim.attributes.end() ? -1 : it->second;
    };
    const int posIdx = attr("POSITION");
    if (posIdx < 0) ctx_.invalid(label + ": primitive has no POSITION");
    PrimitiveArrays a;
    a.positions = gltf::readFloatAccessor(m_, posIdx, 3, label + ": POSITION", maxVertices_, vertexLimitText_, ctx_);
    const size_t count = a.vertexCount();
    auto optional = [&](const char* key, int components, std::vector<float>& outValues) {
      const int idx = attr(key);
      if (idx < 0) return;
      outValues = gltf::readFloatAccessor(m_, idx, components, label + ": " + key, maxVertices_, vertexLimitText_, ctx_);
      if (outValues.size() / size_t(components) != count)
        ctx_.invalid(label + ": " + key + " count differs from POSITION count");
    };
    optional("NORMAL", 3, a.normals);
    optional("TEXCOORD_0", 2, a.texcoords);
    optional("TANGENT", 4, a.tangents);
    if (prim.indices >= 0) {
      a.indexed = true;
      a.indices = gltf::readIndexAccessor(m_, prim.indices, count, label + ": indices", 3 * maxVertices_ + 2,
                                          "three indices per triangle of " + triangleLimitText_, ctx_);
    }
    return a;
  }

  void appendPrimitive(const tinygltf::Primitive& prim, const glm::dmat4& world, size_t meshIndex,
                       size_t primIndex, size_t nodeIndex) {
    const std::string label = "mesh " + std::to_string(meshIndex) + quoted(m_.meshes[meshIndex].name) +
                              " primitive " + std::to_string(primIndex);
    if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
        prim.mode != TINYGLTF_MODE_TRIANGLE_FAN)
      ctx_.unsupported(label + ": mode " + std::to_string(prim.mode) +
                       " (points or lines) is not supported: triangles only");
    PrimitiveArrays a = readArrays(prim, label);
    const size_t count = a.vertexCount();
    if (!a.indexed) {
      a.indices.resize(count);
      for (size_t i = 0; i < count; ++i) a.indices[i] = uint32_t(i);
    }
    if (prim.mode == TINYGLTF_MODE_TRIANGLES && a.indices.size() % 3 != 0)
      ctx_.invalid(label + (a.indexed ? ": indices" : ": non-indexed vertex") + " count " +
                   std::to_string(a.indices.size()) + " is not a multiple of 3");
    a.indices = triangulate(prim.mode, std::move(a.indices));
    if (a.indices.empty()) ctx_.invalid(label + ": no triangles");

    // Node instancing lets a small file reference one big accessor many times: the limits
    // count what is drawn.
    triangles_ += a.indices.size() / 3;
    vertices_ += count;
    if (triangles_ > limits_.maxTriangles)
      ctx_.limit("more than " + triangleLimitText_ + " at " + label);
    if (vertices_ > maxVertices_) ctx_.limit("more than " + vertexLimitText_ + " at " + label);

    uint32_t material = 0;
    if (prim.material >= 0) {
      if (size_t(prim.material) >= m_.materials.size())
        ctx_.invalid(label + ": material " + std::to_string(prim.material) + " out of range");
      material = uint32_t(prim.material);
    } else {
      material = defaultMaterial();
    }

    ModelPrimitive out;
    out.material = material;
    out.meshIndex = uint32_t(meshIndex);
    out.primitiveIndex = uint32_t(primIndex);
    out.nodeIndex = uint32_t(nodeIndex);
    out.hasTexcoords = !a.texcoords.empty();
    buildMesh(a, world, label, out);
    meshesDrawn_.insert(meshIndex);
    out_.primitives.push_back(std::move(out));
  }

  void buildMesh(const PrimitiveArrays& a, const glm::dmat4& world, const std::string& label, ModelPrimitive& out) {
    const size_t count = a.vertexCount();
    MeshData& part = out.mesh;
    part.vertices.resize(count);
    // Normals transform with the inverse transpose so they stay perpendicular under non-uniform
    // scale; a mirroring transform (negative determinant) reverses the triangles' winding.
    const glm::dmat3 linear(world);
    const double det = glm::determinant(linear);
    if (!std::isfinite(det) || std::abs(det) < 1e-300) ctx_.invalid(label + ": singular node transform");
    const glm::dmat3 normalMatrix = glm::transpose(glm::inverse(linear));
    for (size_t i = 0; i < count; ++i) {
      Vertex& v = part.vertices[i];
      const glm::dvec4 p = world * glm::dvec4(a.positions[3 * i], a.positions[3 * i + 1], a.positions[3 * i + 2], 1.0);
      for (int c = 0; c < 3; ++c)
        if (!(std::abs(p[c]) <= kMaxCoordinate))
          ctx_.invalid(label + ": POSITION " + std::to_string(i) + " lies beyond +-" +
                       std::to_string(int64_t(kMaxCoordinate)) + " (huge positions are refused)");
      v.position = glm::vec3(p);
      v.uv = a.texcoords.empty() ? glm::vec2(0.0f) : glm::vec2(a.texcoords[2 * i], a.texcoords[2 * i + 1]);
      if (!a.normals.empty()) {
        glm::dvec3 n = normalMatrix * glm::dvec3(a.normals[3 * i], a.normals[3 * i + 1], a.normals[3 * i + 2]);
        const double len = glm::length(n);
        v.normal = (len > 0.0 && std::isfinite(len)) ? glm::vec3(n / len) : glm::vec3(0.0f);
      } else {
        v.normal = glm::vec3(0.0f);
      }
    }
    part.indices = a.indices;
    if (det < 0.0)
      for (size_t t = 0; t + 2 < part.indices.size(); t += 3) std::swap(part.indices[t + 1], part.indices[t + 2]);

    // Only a primitive without normals gets area-weighted smooth normals; unusable
    // (zero-length) file normals are repaired from the same computation.
    bool needNormals = a.normals.empty();
    for (const Vertex& v : part.vertices) needNormals = needNormals || v.normal == glm::vec3(0.0f);
    if (needNormals) {
      std::vector<glm::vec3> authored;
      if (!a.normals.empty())
        for (const Vertex& v : part.vertices) authored.push_back(v.normal);
      computeSmoothNormals(part);
      for (size_t i = 0; i < authored.size(); ++i)
        if (authored[i] != glm::vec3(0.0f)) part.vertices[i].normal = authored[i];
    }
    out.normalsComputed = needNormals;
    out.tangentsFromFile = !a.tangents.empty() && !a.normals.empty() && fileTangents(a, linear, det, part);
    if (!out.tangentsFromFile) computeTangents(part);
    computeBounds(part);
  }

  // TANGENT transformed by the node's matrix and made orthonormal to the normal; false (and
  // computed tangents instead) when any of them is unusable.
  static bool fileTangents(const PrimitiveArrays& a, const glm::dmat3& linear, double det, MeshData& part) {
    std::vector<glm::vec4> frames(part.vertices.size());
    for (size_t i = 0; i < part.vertices.size(); ++i) {
      const glm::dvec3 n = part.vertices[i].normal;
      glm::dvec3 t = linear * glm::dvec3(a.tangents[4 * i], a.tangents[4 * i + 1], a.tangents[4 * i + 2]);
      t -= n * glm::dot(n, t);
      const double len = glm::length(t);
      if (!(len > 1e-12) || !std::isfinite(len)) return false;
      // Mirroring flips the handedness of the frame as it flips the winding.
      const double w = (a.tangents[4 * i + 3] < 0.0f ? -1.0 : 1.0) * (det < 0.0 ? -1.0 : 1.0);
      frames[i] = glm::vec4(glm::vec3(t / len), float(w));
    }
    for (size_t i = 0; i < frames.size(); ++i) part.vertices[i].tangent = frames[i];
    return true;
  }

  // glTF's default material (white, metallic 1, roughness 1), added once when a primitive has none.
  uint32_t defaultMaterial() {
    if (!defaultMaterial_) {
      ModelMaterial mat;
      mat.name = "default";
      defaultMaterial_ = uint32_t(out_.materials.size());
      out_.materials.push_back(mat);
    }
    return *defaultMaterial_;
  }

  const tinygltf::Model& m_;
  const ImportLimits& limits_;
  const ImportContext& ctx_;
  ModelData& out_;
  std::vector<bool> visited_;
  std::set<size_t> meshesDrawn_;
  std::optional<uint32_t> defaultMaterial_;
  uint64_t triangles_ = 0, vertices_ = 0, maxVertices_ = 0;
  std::string triangleLimitText_, vertexLimitText_;
};

}  // namespace

bool isSupportedRequiredExtension(std::string_view extension) {
  return extension == gltf::kDracoExtension || extension == "KHR_mesh_quantization";
}

ModelData importModel(std::string_view bytes, std::string_view name, const ImportLimits& limits) {
  const ImportContext ctx(name);
  gltf::Document doc = gltf::parseDocument(bytes, ctx);
  const tinygltf::Model& m = doc.model;
  ModelData out;
  out.extensionsUsed = doc.extensionsUsed;
  out.warnings = doc.warnings;

  MaterialReader materials(m, ctx, out);
  for (size_t i = 0; i < m.materials.size(); ++i) out.materials.push_back(materials.read(i));
  std::set<std::string> seen;
  for (const ModelMaterial& mat : out.materials)
    if (!seen.insert(mat.name).second)
      warn(out, "material name '" + mat.name.substr(0, 64) + "' is used twice; scene.skin_materials names both");

  Importer importer(m, limits, ctx, out);
  importer.walkDefaultScene();
  if (out.primitives.empty()) ctx.invalid("the default scene has no triangle mesh (zero triangles)");
  out.meshCount = importer.meshCount();
  out.boundsMin = out.primitives.front().mesh.boundsMin;
  out.boundsMax = out.primitives.front().mesh.boundsMax;
  for (const ModelPrimitive& p : out.primitives) {
    out.triangleCount += p.mesh.indices.size() / 3;
    out.vertexCount += p.mesh.vertices.size();
    out.boundsMin = glm::min(out.boundsMin, p.mesh.boundsMin);
    out.boundsMax = glm::max(out.boundsMax, p.mesh.boundsMax);
  }

  // The environment's occlusion of the model by itself, over all of its primitives.
  if (limits.bakeOcclusion) {
    std::vector<MeshData*> meshes;
    for (ModelPrimitive& p : out.primitives) meshes.push_back(&p.mesh);
    bakeOcclusion(meshes);
  }

  // Last: the most expensive step runs only for geometry that passed.
  out.images = gltf::decodeModelImages(m, limits, ctx);
  for (const ModelMaterial& mat : out.materials) {
    if (mat.baseColorTexture) out.images[mat.baseColorTexture->image].colour = true;
    for (const auto& slot : {mat.metallicRoughnessTexture, mat.normalTexture, mat.occlusionTexture})
      if (slot) out.images[slot->image].data = true;
  }
  return out;
}

}  // namespace sss
