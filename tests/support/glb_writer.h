// A small glTF 2.0 writer for tests: models are generated in code (no third-party model is
// committed). GltfBuilder collects a JSON document and one binary buffer; glb() packs them as
// a .glb, gltf() as a .gltf with data: URIs. Tests break one thing in doc() to make bad input.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace sss::test {

struct MeshArrays {
  std::vector<float> positions;  // xyz
  std::vector<float> normals;    // xyz
  std::vector<float> uvs;        // uv
  std::vector<uint32_t> indices;
  size_t vertexCount() const { return positions.size() / 3; }
  size_t triangleCount() const { return indices.size() / 3; }
};

MeshArrays uvSphere(uint32_t segments, uint32_t rings, float radius);
MeshArrays cube(float halfSize);
MeshArrays card(float width, float height);  // in z = 0, facing +Z, uv (0,0) top left
MeshArrays grid(uint32_t quadsPerSide, float size);  // 2 n^2 triangles in z = 0, facing +Z

class GltfBuilder {
 public:
  GltfBuilder();
  nlohmann::json& doc() { return doc_; }
  std::string& bin() { return bin_; }

  // Appends bytes to the buffer (4-byte aligned) as a buffer view; its index.
  int addView(std::string_view bytes, int byteStride = 0);
  int addAccessor(int view, int componentType, size_t count, const std::string& type,
                  const nlohmann::json& extra = nlohmann::json::object());
  int addFloats(const std::vector<float>& values, const std::string& type);  // VEC2/3/4
  int addIndices(const std::vector<uint32_t>& indices);  // uint16 when they fit, else uint32
  // {"attributes":{POSITION, NORMAL?, TEXCOORD_0?},"indices","material"?}
  nlohmann::json primitive(const MeshArrays& mesh, int material = -1, bool normals = true, bool uvs = true);
  int addImage(std::string_view encoded, const std::string& mimeType, const std::string& name = {});
  int addTexture(int image, int sampler = -1);
  int addMaterial(const nlohmann::json& material);
  int addMesh(const nlohmann::json& primitives, const std::string& name = {});
  int addNode(const nlohmann::json& node);  // not a root
  int addRootNode(const nlohmann::json& node);  // also listed in scene 0

  std::string glb() const;
  std::string gltf() const;  // buffer as a data: URI, images too

 private:
  int push(const char* array, const nlohmann::json& value);
  nlohmann::json doc_;
  std::string bin_;
};

// JSON text and binary chunk as a .glb (both padded to 4 bytes); `declaredJsonLength` lets a
// test lie about the JSON chunk's length.
std::string packGlb(std::string json, std::string bin, int64_t declaredJsonLength = -1);
std::string base64(std::string_view bytes);
// A width x height PNG of one colour (stb_image_write through sss_codec).
std::string solidPng(uint32_t width, uint32_t height, uint8_t r, uint8_t g, uint8_t b, uint8_t a = 255);
std::string checkerJpeg(uint32_t width, uint32_t height);
// A valid 1x1 PNG whose header claims width x height (the pixel data stays 1x1).
std::string pngClaiming(uint32_t width, uint32_t height);
// A 16x16 PNG with an intact header and corrupt pixel data: its header reads, it does not decode.
std::string corruptPng();

// The test scene: a textured UV sphere with a skin material (extras.skin), a cube with a
// non-skin material, an alpha-masked card, under nodes with TRS and matrix transforms.
struct TestSceneOptions {
  uint32_t sphereSegments = 24, sphereRings = 12;
  uint32_t textureSize = 16;
  bool draco = false;  // the sphere as a KHR_draco_mesh_compression primitive
};
std::string testSceneGlb(const TestSceneOptions& options = {});
GltfBuilder testScene(const TestSceneOptions& options = {});

// KHR_draco_mesh_compression: the mesh encoded with Draco into `b`, as a primitive whose
// accessors carry only counts (Draco may reorder and weld vertices; the counts match its output).
nlohmann::json dracoPrimitive(GltfBuilder& b, const MeshArrays& mesh, int material);
// The test scene with a Draco sphere whose bitstream starts with 24 garbage bytes.
std::string corruptDracoSceneGlb();

}  // namespace sss::test
