// Unit tests of the model import (renderer/scene/model_import.h): the generated test scene
// (textured skin sphere, non-skin cube, alpha-masked card, node transforms), every material
// field, computed normals and tangents, Draco, .gltf with data URIs, the limits, and refusals
// that name their cause. The built-in head imports through the same path and equals what the
// renderer draws.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "glb_writer.h"
#include "scene/assets.h"
#include "scene/builtin_head.h"
#include "scene/gltf_loader.h"
#include "scene/model_import.h"
#include "scene/occlusion.h"
#include "view_setup.h"

namespace {

using nlohmann::json;
using sss::ImportLimits;
using sss::ModelData;
using sss::ModelImportError;
using sss::importModel;
using namespace sss::test;

ModelData import(const std::string& bytes, const ImportLimits& limits = {}) {
  return importModel(bytes, "test.glb", limits);
}

// The error of importing `bytes`; fails the test when it imports.
ModelImportError refusal(const std::string& bytes, const ImportLimits& limits = {}) {
  try {
    import(bytes, limits);
  } catch (const ModelImportError& e) {
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a ModelImportError: " << e.what();
    return ModelImportError(ModelImportError::Kind::Invalid, "");
  }
  ADD_FAILURE() << "imported";
  return ModelImportError(ModelImportError::Kind::Invalid, "");
}

void expectRefusal(const std::string& bytes, ModelImportError::Kind kind, const std::vector<std::string>& mentions,
                   const ImportLimits& limits = {}) {
  const ModelImportError e = refusal(bytes, limits);
  const std::string msg = e.what();
  EXPECT_EQ(int(e.kind()), int(kind)) << msg;
  EXPECT_EQ(msg.rfind("test.glb: ", 0), 0u) << msg;
  for (const std::string& m : mentions) EXPECT_NE(msg.find(m), std::string::npos) << "want '" << m << "' in: " << msg;
}

const sss::ModelMaterial& material(const ModelData& m, const std::string& name) {
  for (const auto& mat : m.materials)
    if (mat.name == name) return mat;
  throw std::runtime_error("no material " + name);
}

const sss::ModelPrimitive& primitiveOfMesh(const ModelData& m, uint32_t mesh) {
  for (const auto& p : m.primitives)
    if (p.meshIndex == mesh) return p;
  throw std::runtime_error("no primitive of mesh " + std::to_string(mesh));
}

TEST(ModelImport, TestSceneCountsAndImages) {
  const ModelData m = import(testSceneGlb());
  ASSERT_EQ(m.primitives.size(), 3u);
  EXPECT_EQ(m.meshCount, 3u);
  EXPECT_EQ(m.materials.size(), 3u);
  const MeshArrays sphere = uvSphere(24, 12, 0.08f);
  EXPECT_EQ(m.triangleCount, sphere.triangleCount() + 12 + 2);
  EXPECT_EQ(m.vertexCount, sphere.vertexCount() + 24 + 4);
  ASSERT_EQ(m.images.size(), 5u);
  EXPECT_EQ(m.textureCount(), 5u);
  EXPECT_EQ(m.images[0].name, "skin_albedo");
  EXPECT_EQ(m.images[0].mimeType, "image/jpeg");
  EXPECT_TRUE(m.images[0].colour);
  EXPECT_FALSE(m.images[0].data);
  EXPECT_TRUE(m.images[1].data);  // normal map
  EXPECT_EQ(m.images[1].pixels.width, 16u);
  ASSERT_EQ(m.images[1].pixels.rgba.size(), 16u * 16u * 4u);
  EXPECT_EQ(m.images[1].pixels.rgba[0], 128);
  EXPECT_EQ(m.images[1].pixels.rgba[2], 255);
  // The mask: opaque left half, transparent right half.
  const auto& mask = m.images[4].pixels;
  EXPECT_EQ(mask.rgba[3], 255);
  EXPECT_EQ(mask.rgba[(mask.width - 1) * 4 + 3], 0);
  EXPECT_GT(m.cpuBytes(), 5u * 16 * 16 * 4);
  EXPECT_TRUE(m.warnings.empty()) << m.warnings.front();
}

TEST(ModelImport, EveryMaterialField) {
  const ModelData m = import(testSceneGlb());
  const auto& skin = material(m, "Skin");
  EXPECT_EQ(skin.baseColorFactor, glm::vec4(1.0f, 0.8f, 0.7f, 1.0f));
  ASSERT_TRUE(skin.baseColorTexture);
  EXPECT_EQ(skin.baseColorTexture->image, 0u);
  EXPECT_EQ(skin.baseColorTexture->wrapS, sss::TextureWrap::ClampToEdge);
  EXPECT_EQ(skin.baseColorTexture->wrapT, sss::TextureWrap::MirroredRepeat);
  EXPECT_FLOAT_EQ(skin.metallicFactor, 0.0f);
  EXPECT_FLOAT_EQ(skin.roughnessFactor, 0.45f);
  ASSERT_TRUE(skin.metallicRoughnessTexture);
  EXPECT_EQ(skin.metallicRoughnessTexture->image, 2u);
  EXPECT_EQ(skin.metallicRoughnessTexture->wrapS, sss::TextureWrap::Repeat);
  ASSERT_TRUE(skin.normalTexture);
  EXPECT_EQ(skin.normalTexture->image, 1u);
  EXPECT_FLOAT_EQ(skin.normalScale, 0.8f);
  ASSERT_TRUE(skin.occlusionTexture);
  EXPECT_EQ(skin.occlusionTexture->image, 3u);
  EXPECT_FLOAT_EQ(skin.occlusionStrength, 0.5f);
  EXPECT_EQ(skin.alphaMode, sss::AlphaMode::Opaque);
  EXPECT_FALSE(skin.doubleSided);
  EXPECT_EQ(skin.skin, true);

  const auto& plastic = material(m, "Plastic");
  EXPECT_EQ(plastic.baseColorFactor, glm::vec4(0.2f, 0.4f, 0.9f, 1.0f));
  EXPECT_FALSE(plastic.baseColorTexture);
  EXPECT_FALSE(plastic.normalTexture);
  EXPECT_FLOAT_EQ(plastic.metallicFactor, 0.1f);
  EXPECT_FLOAT_EQ(plastic.roughnessFactor, 0.6f);
  EXPECT_EQ(plastic.skin, false);

  const auto& lashes = material(m, "Lashes");
  EXPECT_EQ(lashes.alphaMode, sss::AlphaMode::Mask);
  EXPECT_FLOAT_EQ(lashes.alphaCutoff, 0.4f);
  EXPECT_TRUE(lashes.doubleSided);
  EXPECT_FALSE(lashes.skin.has_value());
  EXPECT_FLOAT_EQ(lashes.roughnessFactor, 1.0f);  // the glTF default
  EXPECT_EQ(lashes.baseColorFactor, glm::vec4(1.0f));
  EXPECT_TRUE(m.images[4].colour);

  // Each primitive points at its material.
  EXPECT_EQ(m.materials[primitiveOfMesh(m, 0).material].name, "Skin");
  EXPECT_EQ(m.materials[primitiveOfMesh(m, 1).material].name, "Plastic");
  EXPECT_EQ(m.materials[primitiveOfMesh(m, 2).material].name, "Lashes");
}

TEST(ModelImport, BlendAndDefaultMaterial) {
  GltfBuilder b;
  const int blend = b.addMaterial({{"alphaMode", "BLEND"}});
  b.addRootNode({{"mesh", b.addMesh(json::array({b.primitive(card(1, 1), blend), b.primitive(cube(1))}))}});
  const ModelData m = import(b.glb());
  ASSERT_EQ(m.materials.size(), 2u);
  EXPECT_EQ(m.materials[0].name, "material 0");
  EXPECT_EQ(m.materials[0].alphaMode, sss::AlphaMode::Blend);
  EXPECT_FLOAT_EQ(m.materials[0].alphaCutoff, 0.5f);
  // A primitive without a material gets glTF's default one.
  EXPECT_EQ(m.materials[1].name, "default");
  EXPECT_FLOAT_EQ(m.materials[1].metallicFactor, 1.0f);
  EXPECT_EQ(m.primitives[1].material, 1u);
}

TEST(ModelImport, NodeTransformsApplied) {
  const ModelData m = import(testSceneGlb());
  // Sphere: translated by -0.1 in x, radius 0.08.
  const auto& sphere = primitiveOfMesh(m, 0).mesh;
  EXPECT_NEAR(sphere.boundsMin.x, -0.18f, 1e-5f);
  EXPECT_NEAR(sphere.boundsMax.x, -0.02f, 1e-5f);
  EXPECT_NEAR(sphere.boundsMax.y, 0.08f, 1e-5f);
  // Cube: the child's matrix scales by 2 (half size 0.1), the parent rotates about Y and lifts by 0.2.
  const auto& cubeMesh = primitiveOfMesh(m, 1).mesh;
  EXPECT_NEAR(cubeMesh.boundsMin.y, 0.1f, 1e-5f);
  EXPECT_NEAR(cubeMesh.boundsMax.y, 0.3f, 1e-5f);
  EXPECT_NEAR(cubeMesh.boundsMax.x, 0.1f, 1e-5f);
  // The cube's +X face (its first four vertices) faces -Z after 90 degrees about +Y.
  EXPECT_NEAR(cubeMesh.vertices[0].normal.z, -1.0f, 1e-5f);
  EXPECT_NEAR(cubeMesh.vertices[0].position.z, -0.1f, 1e-5f);
  // Card: translated to (0.15, 0, 0.05), still facing +Z.
  const auto& cardMesh = primitiveOfMesh(m, 2).mesh;
  EXPECT_NEAR(cardMesh.boundsMin.x, 0.10f, 1e-5f);
  EXPECT_NEAR(cardMesh.boundsMax.z, 0.05f, 1e-5f);
  EXPECT_NEAR(cardMesh.vertices[0].normal.z, 1.0f, 1e-6f);
  // Model bounds are the union.
  EXPECT_NEAR(m.boundsMin.x, -0.18f, 1e-5f);
  EXPECT_NEAR(m.boundsMax.y, 0.3f, 1e-5f);
  EXPECT_DOUBLE_EQ(m.suggestedScale(), 1.0);  // about 40 cm: head size
}

TEST(ModelImport, MirroringFlipsWindingAndTangentSign) {
  GltfBuilder b;
  MeshArrays q = card(1, 1);
  json prim = b.primitive(q);
  prim["attributes"]["TANGENT"] = b.addFloats({1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1}, "VEC4");
  b.addRootNode({{"mesh", b.addMesh(json::array({prim}))}, {"scale", {-1, 1, 1}}});
  const ModelData m = import(b.glb());
  const auto& mesh = m.primitives[0].mesh;
  EXPECT_TRUE(m.primitives[0].tangentsFromFile);
  EXPECT_EQ(mesh.indices, (std::vector<uint32_t>{0, 2, 1, 0, 3, 2}));
  EXPECT_NEAR(mesh.vertices[0].tangent.x, -1.0f, 1e-6f);
  EXPECT_EQ(mesh.vertices[0].tangent.w, -1.0f);
  // The triangle is still counter-clockwise seen along its normal.
  const glm::vec3 a = mesh.vertices[mesh.indices[0]].position, b1 = mesh.vertices[mesh.indices[1]].position,
                  c = mesh.vertices[mesh.indices[2]].position;
  EXPECT_GT(glm::dot(glm::cross(b1 - a, c - a), mesh.vertices[0].normal), 0.0f);
}

TEST(ModelImport, ComputesMissingNormalsAndTangents) {
  GltfBuilder b;
  const MeshArrays sphere = uvSphere(16, 8, 1.0f);
  b.addRootNode({{"mesh", b.addMesh(json::array({b.primitive(sphere, -1, /*normals=*/false)}))}});
  const ModelData m = import(b.glb());
  const auto& p = m.primitives[0];
  EXPECT_TRUE(p.normalsComputed);
  EXPECT_FALSE(p.tangentsFromFile);
  for (const sss::Vertex& v : p.mesh.vertices) {
    EXPECT_GT(glm::dot(v.normal, glm::normalize(v.position)), 0.95f);  // outward and smooth
    EXPECT_NEAR(glm::dot(v.normal, glm::vec3(v.tangent)), 0.0f, 1e-4f);
    EXPECT_NEAR(glm::length(glm::vec3(v.tangent)), 1.0f, 1e-4f);
  }
}

TEST(ModelImport, MissingTexcoordsMeansUntextured) {
  GltfBuilder b;
  b.addRootNode({{"mesh", b.addMesh(json::array({b.primitive(cube(1), -1, true, /*uvs=*/false)}))}});
  const ModelData m = import(b.glb());
  EXPECT_FALSE(m.primitives[0].hasTexcoords);
  for (const sss::Vertex& v : m.primitives[0].mesh.vertices) EXPECT_EQ(v.uv, glm::vec2(0.0f));
  // The head loader still needs UVs.
  EXPECT_THROW(sss::loadGltfMeshFromMemory(b.glb(), "nouv.glb"), sss::AssetError);
}

TEST(ModelImport, TriangleStripsAndFans) {
  GltfBuilder b;
  MeshArrays q = card(1, 1);
  q.indices = {0, 1, 3, 2};  // a strip: (0,1,3), then (1,2,3) with the winding kept
  json strip = b.primitive(q);
  strip["mode"] = 5;
  MeshArrays f = card(1, 1);
  f.indices = {0, 1, 2, 3};  // a fan about 0: (1,2,0), (2,3,0)
  json fan = b.primitive(f);
  fan["mode"] = 6;
  b.addRootNode({{"mesh", b.addMesh(json::array({strip, fan}))}});
  const ModelData m = import(b.glb());
  EXPECT_EQ(m.primitives[0].mesh.indices, (std::vector<uint32_t>{0, 1, 3, 1, 2, 3}));
  EXPECT_EQ(m.primitives[1].mesh.indices, (std::vector<uint32_t>{1, 2, 0, 2, 3, 0}));
  EXPECT_EQ(m.triangleCount, 4u);
}

TEST(ModelImport, StripsAndFansOfFewerThanThreeVerticesAreRefused) {
  // Found by fuzz_gltf: a fan of two indices passed as a "triangle list" of two.
  for (const int mode : {5, 6}) {
    for (const std::vector<uint32_t>& indices : {std::vector<uint32_t>{0, 1}, std::vector<uint32_t>{2}}) {
      GltfBuilder b;
      MeshArrays q = card(1, 1);
      q.indices = indices;
      json prim = b.primitive(q);
      prim["mode"] = mode;
      b.addRootNode({{"mesh", b.addMesh(json::array({prim}))}});
      expectRefusal(b.glb(), ModelImportError::Kind::Invalid, {"primitive 0", "no triangles"});
      EXPECT_THROW(sss::loadGltfMeshFromMemory(b.glb(), "short.glb"), sss::AssetError);
    }
  }
}

TEST(ModelImport, GltfWithDataUrisEqualsGlb) {
  const GltfBuilder b = testScene();
  // Images as data: URIs too, not buffer views.
  GltfBuilder text = b;
  for (json& image : text.doc()["images"]) {
    const json& view = text.doc()["bufferViews"][image["bufferView"].get<size_t>()];
    const std::string bytes = text.bin().substr(view["byteOffset"].get<size_t>(), view["byteLength"].get<size_t>());
    image = {{"uri", "data:" + image["mimeType"].get<std::string>() + ";base64," + base64(bytes)}, {"name", image["name"]}};
  }
  const ModelData fromGltf = import(text.gltf());
  const ModelData fromGlb = import(b.glb());
  EXPECT_EQ(fromGltf.triangleCount, fromGlb.triangleCount);
  EXPECT_EQ(fromGltf.materials, fromGlb.materials);
  ASSERT_EQ(fromGltf.images.size(), fromGlb.images.size());
  for (size_t i = 0; i < fromGlb.images.size(); ++i) EXPECT_EQ(fromGltf.images[i], fromGlb.images[i]) << i;
  EXPECT_EQ(fromGltf.primitives[0].mesh.vertices.size(), fromGlb.primitives[0].mesh.vertices.size());
}

TEST(ModelImport, DracoCompressedPrimitiveDecodes) {
  TestSceneOptions o;
  o.draco = true;
  const ModelData m = import(testSceneGlb(o));
  EXPECT_EQ(m.extensionsUsed, std::vector<std::string>{"KHR_draco_mesh_compression"});
  const auto& sphere = primitiveOfMesh(m, 0);
  const MeshArrays reference = uvSphere(24, 12, 0.08f);
  EXPECT_EQ(sphere.mesh.indices.size(), reference.indices.size());
  EXPECT_TRUE(sphere.hasTexcoords);
  EXPECT_FALSE(sphere.normalsComputed);
  // Quantised to 16 bits: every vertex still lies on the sphere around (-0.1, 0, 0).
  for (const sss::Vertex& v : sphere.mesh.vertices)
    EXPECT_NEAR(glm::length(v.position - glm::vec3(-0.1f, 0, 0)), 0.08f, 1e-4f);
  EXPECT_EQ(m.materials[sphere.material].name, "Skin");
}

// ---- limits ---------------------------------------------------------------------------------

TEST(ModelImport, TriangleLimitNamesItsFlag) {
  ImportLimits limits;
  limits.maxTriangles = 100;
  expectRefusal(testSceneGlb(), ModelImportError::Kind::Limit, {"--max-model-triangles", "mesh 0 'Sphere'"}, limits);
  limits.maxTriangles = 500;  // the vertices fit (3 x 500), the sphere's 528 triangles do not
  expectRefusal(testSceneGlb(), ModelImportError::Kind::Limit, {"more than the limit of 500 triangles (--max-model-triangles)"}, limits);
  limits.maxTriangles = 1000;
  EXPECT_NO_THROW(import(testSceneGlb(), limits));
}

TEST(ModelImport, TextureSideLimitIsCheckedFromTheHeader) {
  GltfBuilder b;
  const std::string claim = pngClaiming(30000, 30000);
  EXPECT_LT(claim.size(), 200u);
  const int image = b.addImage(claim, "image/png", "huge");
  const int mat = b.addMaterial({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", b.addTexture(image)}}}}}});
  b.addRootNode({{"mesh", b.addMesh(json::array({b.primitive(card(1, 1), mat)}))}});
  expectRefusal(b.glb(), ModelImportError::Kind::Limit, {"image 0 'huge'", "30000 x 30000", "--max-texture-size"});
}

TEST(ModelImport, TextureBytesLimitNamesItsFlag) {
  ImportLimits limits;
  limits.maxTextureBytes = 3 * 16 * 16 * 4;  // three of the five 16x16 images
  expectRefusal(testSceneGlb(), ModelImportError::Kind::Limit, {"image 3", "--max-texture-bytes"}, limits);
  limits.maxTextureSide = 8;
  expectRefusal(testSceneGlb(), ModelImportError::Kind::Limit, {"image 0 'skin_albedo'", "16 x 16", "--max-texture-size"},
                limits);
}

// ---- refusals -------------------------------------------------------------------------------

GltfBuilder cardModel() {
  GltfBuilder b;
  b.addRootNode({{"mesh", b.addMesh(json::array({b.primitive(card(1, 1))}), "Card")}});
  return b;
}

TEST(ModelImport, ContainerRefusals) {
  const std::string good = cardModel().glb();
  using K = ModelImportError::Kind;
  expectRefusal("", K::Invalid, {"shorter than a glTF binary header"});
  expectRefusal("PK\x03\x04 not a model at all", K::Invalid, {"not a glTF file", "'PK"});
  expectRefusal(good.substr(0, good.size() / 2), K::Invalid, {"truncated", "declares"});
  std::string v1 = good;
  v1[4] = 1;
  expectRefusal(v1, K::Unsupported, {"version 1"});
  // The JSON chunk claims more bytes than the file holds.
  GltfBuilder b = cardModel();
  expectRefusal(packGlb(b.doc().dump(), b.bin(), 1 << 20), K::Invalid, {"JSON chunk claims 1048576 bytes"});
  expectRefusal(packGlb("{\"asset\":", ""), K::Invalid, {"JSON is not valid"});
  expectRefusal(packGlb(std::string(200, '[') + std::string(200, ']'), ""), K::Invalid, {"nested deeper than 100"});
  std::string flipped = good;
  flipped[flipped.size() - 60] ^= 0x40;  // still a valid container: a changed float is fine
  EXPECT_NO_THROW(import(flipped));
}

TEST(ModelImport, GeometryRefusalsNameTheCause) {
  using K = ModelImportError::Kind;
  {  // An index past the vertex count.
    GltfBuilder b;
    MeshArrays q = card(1, 1);
    q.indices[4] = 9;
    b.addRootNode({{"mesh", b.addMesh(json::array({b.primitive(q)}))}});
    expectRefusal(b.glb(), K::Invalid, {"mesh 0 primitive 0: indices", "index 9", "vertex count 4"});
  }
  {  // An accessor reading past its buffer view.
    GltfBuilder b = cardModel();
    b.doc()["accessors"][0]["count"] = 40;
    expectRefusal(b.glb(), K::Invalid, {"mesh 0 'Card' primitive 0: POSITION (accessor 0)", "past the end of its buffer view"});
  }
  {  // An accessor index out of range.
    GltfBuilder b = cardModel();
    b.doc()["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = 17;
    expectRefusal(b.glb(), K::Invalid, {"NORMAL", "accessor 17 out of range"});
  }
  {  // A buffer view outside its buffer.
    GltfBuilder b = cardModel();
    b.doc()["bufferViews"][1]["byteOffset"] = 4000;
    expectRefusal(b.glb(), K::Invalid, {"bufferView 1", "outside buffer 0"});
  }
  {  // NaN and huge positions.
    GltfBuilder b;
    MeshArrays q = card(1, 1);
    q.positions[4] = std::numeric_limits<float>::quiet_NaN();
    b.addRootNode({{"mesh", b.addMesh(json::array({b.primitive(q)}))}});
    expectRefusal(b.glb(), K::Invalid, {"POSITION", "element 1 is not finite"});
    GltfBuilder h;
    q = card(1, 1);
    q.positions[0] = 3e7f;
    h.addRootNode({{"mesh", h.addMesh(json::array({h.primitive(q)}))}});
    expectRefusal(h.glb(), K::Invalid, {"POSITION 0 lies beyond", "huge positions"});
    GltfBuilder t = cardModel();  // huge only after the node transform
    t.doc()["nodes"][0]["scale"] = {1e7, 1, 1};
    expectRefusal(t.glb(), K::Invalid, {"huge positions"});
  }
  {  // Zero triangles.
    GltfBuilder b;
    b.addRootNode({{"name", "empty"}});
    expectRefusal(b.glb(), K::Invalid, {"no triangle mesh", "zero triangles"});
  }
  {  // Points.
    GltfBuilder b = cardModel();
    b.doc()["meshes"][0]["primitives"][0]["mode"] = 0;
    expectRefusal(b.glb(), K::Unsupported, {"mesh 0 'Card' primitive 0: mode 0", "triangles only"});
  }
  {  // A cycle in the node graph.
    GltfBuilder b = cardModel();
    b.doc()["nodes"][0]["children"] = {0};
    expectRefusal(b.glb(), K::Invalid, {"node 0 is reached twice"});
  }
  {  // A material index out of range.
    GltfBuilder b = cardModel();
    b.doc()["meshes"][0]["primitives"][0]["material"] = 3;
    expectRefusal(b.glb(), K::Invalid, {"material 3 out of range"});
  }
  {  // A texture naming a missing image, a bad alphaMode.
    GltfBuilder b = cardModel();
    b.doc()["textures"] = json::array({json{{"source", 5}}});
    b.doc()["materials"] = json::array({json{{"name", "Eyes"}, {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
    expectRefusal(b.glb(), K::Invalid, {"material 0 'Eyes': baseColorTexture", "image 5, out of range"});
    b.doc()["textures"] = json::array();
    b.doc()["materials"][0] = {{"alphaMode", "ADDITIVE"}};
    expectRefusal(b.glb(), K::Invalid, {"alphaMode 'ADDITIVE'"});
  }
}

TEST(ModelImport, ImageRefusals) {
  using K = ModelImportError::Kind;
  auto withImage = [](const std::string& bytes, const std::string& mime) {
    GltfBuilder b;
    const int image = b.addImage(bytes, mime, "tex");
    const int mat = b.addMaterial({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", b.addTexture(image)}}}}}});
    b.addRootNode({{"mesh", b.addMesh(json::array({b.primitive(card(1, 1), mat)}))}});
    return b.glb();
  };
  expectRefusal(withImage(corruptPng(), "image/png"), K::Invalid, {"image 0 'tex' does not decode"});
  expectRefusal(withImage(solidPng(4, 4, 1, 2, 3).substr(0, 20), "image/png"), K::Invalid, {"image 0 'tex' does not decode"});
  expectRefusal(withImage("GIF89a\x01\x00\x01\x00", "image/gif"), K::Unsupported, {"image 0 'tex': not a PNG or JPEG"});
}

TEST(ModelImport, ExternalUrisAreRefusedUnread) {
  using K = ModelImportError::Kind;
  GltfBuilder b = cardModel();
  json doc = b.doc();
  doc["buffers"] = json::array({json{{"byteLength", b.bin().size()}, {"uri", "/etc/passwd"}}});
  expectRefusal(doc.dump(), K::Unsupported, {"buffer 0: external URI '/etc/passwd' refused", "no file or URL"});
  doc["buffers"][0]["uri"] = "model.bin";
  expectRefusal(packGlb(doc.dump(), ""), K::Unsupported, {"buffer 0", "'model.bin'"});
  GltfBuilder i = cardModel();
  i.doc()["images"] = json::array({json{{"uri", "https://example.com/skin.png"}}});
  expectRefusal(i.gltf(), K::Unsupported, {"image 0: external URI 'https://example.com/skin.png'"});
}

TEST(ModelImport, RequiredExtensionsAreNamed) {
  GltfBuilder b = cardModel();
  b.doc()["extensionsRequired"] = {"KHR_materials_volume"};
  b.doc()["extensionsUsed"] = {"KHR_materials_volume"};
  expectRefusal(b.glb(), ModelImportError::Kind::Unsupported, {"required extension 'KHR_materials_volume'"});
  // Used but not required: imported with a warning.
  b.doc().erase("extensionsRequired");
  const ModelData m = import(b.glb());
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_NE(m.warnings[0].find("KHR_materials_volume"), std::string::npos);
  EXPECT_TRUE(sss::isSupportedRequiredExtension("KHR_draco_mesh_compression"));
  EXPECT_TRUE(sss::isSupportedRequiredExtension("KHR_mesh_quantization"));
}

TEST(ModelImport, CorruptDracoBitstreamIsRefused) {
  expectRefusal(corruptDracoSceneGlb(), ModelImportError::Kind::Invalid, {"mesh 0 'Sphere' primitive 0", "Draco"});
}

// ---- scale, skin rule, built-in head --------------------------------------------------------

TEST(ModelImport, SuggestedScaleUndoesUnitMistakes) {
  GltfBuilder b;
  b.addRootNode({{"mesh", b.addMesh(json::array({b.primitive(cube(12.5f))}))}});  // a 25 cm head in cm
  EXPECT_DOUBLE_EQ(import(b.glb()).suggestedScale(), 0.01);
  b.doc()["nodes"][0]["scale"] = {10, 10, 10};  // in mm
  EXPECT_DOUBLE_EQ(import(b.glb()).suggestedScale(), 0.001);
  b.doc()["nodes"][0]["scale"] = {0.01, 0.01, 0.01};  // 25 cm
  EXPECT_DOUBLE_EQ(import(b.glb()).suggestedScale(), 1.0);
}

TEST(ModelImport, SkinRule) {
  sss::ModelMaterial m;
  m.name = "Face";
  EXPECT_TRUE(sss::isSkinMaterial(m, {"*"}));
  EXPECT_TRUE(sss::isSkinMaterial(m, {"Eyes", "Face"}));
  EXPECT_FALSE(sss::isSkinMaterial(m, {"Eyes"}));
  EXPECT_FALSE(sss::isSkinMaterial(m, {}));
  m.skin = false;  // the file's extras.skin wins over the list
  EXPECT_FALSE(sss::isSkinMaterial(m, {"*"}));
  m.skin = true;
  EXPECT_TRUE(sss::isSkinMaterial(m, {}));
}

TEST(ModelImport, BuiltinHeadEqualsWhatTheRendererDraws) {
  const auto assets = sss::resolveAssetDir(std::nullopt);
  const ModelData head = sss::loadBuiltinHead(assets);
  sss::MeshData drawn = sss::loadGltfMesh(assets / "LeePerrySmith" / "LeePerrySmith.glb");
  // The renderer bakes the head's occlusion itself, beside its start-up (renderer.cpp).
  sss::MeshData* meshes[] = {&drawn};
  sss::bakeOcclusion(meshes);
  ASSERT_EQ(head.primitives.size(), 1u);
  const sss::MeshData& mesh = head.primitives[0].mesh;
  ASSERT_EQ(mesh.vertices.size(), drawn.vertices.size());
  EXPECT_EQ(0, std::memcmp(mesh.vertices.data(), drawn.vertices.data(), mesh.vertices.size() * sizeof(sss::Vertex)));
  EXPECT_EQ(mesh.indices, drawn.indices);
  EXPECT_EQ(head.triangleCount, 17684u);
  EXPECT_EQ(head.placement, sss::headModelMatrix(drawn.boundsMin, drawn.boundsMax));
  ASSERT_EQ(head.materials.size(), 1u);
  const auto& mat = head.materials[0];
  EXPECT_EQ(mat.skin, true);
  EXPECT_EQ(mat.baseColorFactor, glm::vec4(1.0f));
  ASSERT_EQ(head.images.size(), 3u);
  EXPECT_EQ(head.images[mat.baseColorTexture->image].pixels,
            sss::flipRows(sss::loadImage(assets / "LeePerrySmith" / "Map-COL.jpg")));
  EXPECT_EQ(head.images[mat.normalTexture->image].pixels,
            sss::flipRows(sss::loadImage(assets / "LeePerrySmith" / "Infinite-Level_02_Tangent_SmoothUV.jpg")));
  EXPECT_EQ(head.images[mat.specularTexture->image].pixels,
            sss::flipRows(sss::loadImage(assets / "LeePerrySmith" / "Map-SPEC.jpg")));
  // In metres: about 43 cm shoulder to shoulder, so no scale is suggested.
  const glm::vec3 extent = head.worldBoundsMax() - head.worldBoundsMin();
  EXPECT_NEAR(extent.x, 0.43f, 0.01f);
  EXPECT_DOUBLE_EQ(head.suggestedScale(), 1.0);
  // Listing without pixels keeps the sizes.
  const ModelData listed = sss::loadBuiltinHead(assets, false);
  EXPECT_TRUE(listed.images[0].pixels.rgba.empty());
  EXPECT_EQ(listed.images[0].pixels.width, head.images[0].pixels.width);
}

}  // namespace
