// The test glTF writer (glb_writer.h).
#include "glb_writer.h"

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/mesh/triangle_soup_mesh_builder.h>

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "image_codec.h"

namespace sss::test {

using nlohmann::json;

MeshArrays uvSphere(uint32_t segments, uint32_t rings, float radius) {
  MeshArrays m;
  const float pi = 3.14159265358979f;
  for (uint32_t r = 0; r <= rings; ++r) {
    const float v = float(r) / float(rings), theta = v * pi;
    for (uint32_t s = 0; s <= segments; ++s) {
      const float u = float(s) / float(segments), phi = u * 2.0f * pi;
      // Exact poles (sin(pi) is not 0 in floats): their copies weld into one point.
      const float ring = (r == 0 || r == rings) ? 0.0f : std::sin(theta);
      const float x = ring * std::sin(phi), y = r == 0 ? 1.0f : r == rings ? -1.0f : std::cos(theta), z = ring * std::cos(phi);
      m.positions.insert(m.positions.end(), {radius * x, radius * y, radius * z});
      m.normals.insert(m.normals.end(), {x, y, z});
      m.uvs.insert(m.uvs.end(), {u, v});
    }
  }
  for (uint32_t r = 0; r < rings; ++r)
    for (uint32_t s = 0; s < segments; ++s) {
      const uint32_t a = r * (segments + 1) + s, b = a + segments + 1;
      // Counter-clockwise seen from outside.
      if (r != 0) m.indices.insert(m.indices.end(), {a, b, a + 1});
      if (r + 1 != rings) m.indices.insert(m.indices.end(), {a + 1, b, b + 1});
    }
  return m;
}

MeshArrays cube(float h) {
  MeshArrays m;
  // Each face: normal n, axes u and v with cross(u, v) = n.
  const float faces[6][9] = {{1, 0, 0, 0, 0, -1, 0, 1, 0},  {-1, 0, 0, 0, 0, 1, 0, 1, 0},
                             {0, 1, 0, 1, 0, 0, 0, 0, -1},  {0, -1, 0, 1, 0, 0, 0, 0, 1},
                             {0, 0, 1, 1, 0, 0, 0, 1, 0},   {0, 0, -1, -1, 0, 0, 0, 1, 0}};
  for (const auto& f : faces) {
    const uint32_t base = uint32_t(m.vertexCount());
    const float corners[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    for (const auto& c : corners) {
      for (int k = 0; k < 3; ++k) m.positions.push_back(h * (f[k] + c[0] * f[3 + k] + c[1] * f[6 + k]));
      m.normals.insert(m.normals.end(), {f[0], f[1], f[2]});
      m.uvs.insert(m.uvs.end(), {0.5f + 0.5f * c[0], 0.5f - 0.5f * c[1]});
    }
    m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  }
  return m;
}

MeshArrays card(float w, float h) {
  MeshArrays m;
  m.positions = {-w / 2, -h / 2, 0, w / 2, -h / 2, 0, w / 2, h / 2, 0, -w / 2, h / 2, 0};
  m.normals = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  m.uvs = {0, 1, 1, 1, 1, 0, 0, 0};
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

MeshArrays grid(uint32_t n, float size) {
  MeshArrays m;
  for (uint32_t y = 0; y <= n; ++y)
    for (uint32_t x = 0; x <= n; ++x) {
      const float u = float(x) / float(n), v = float(y) / float(n);
      m.positions.insert(m.positions.end(), {(u - 0.5f) * size, (0.5f - v) * size, 0.0f});
      m.normals.insert(m.normals.end(), {0.0f, 0.0f, 1.0f});
      m.uvs.insert(m.uvs.end(), {u, v});
    }
  for (uint32_t y = 0; y < n; ++y)
    for (uint32_t x = 0; x < n; ++x) {
      const uint32_t a = y * (n + 1) + x, b = a + n + 1;  // b is below a
      m.indices.insert(m.indices.end(), {a, b, a + 1, a + 1, b, b + 1});
    }
  return m;
}

GltfBuilder::GltfBuilder() {
  doc_ = {{"asset", {{"version", "2.0"}, {"generator", "sss tests"}}}, {"scene", 0},
          {"scenes", json::array({json{{"nodes", json::array()}}})}};
}

int GltfBuilder::push(const char* array, const json& value) {
  json& a = doc_[array];
  if (!a.is_array()) a = json::array();
  a.push_back(value);
  return int(a.size() - 1);
}

int GltfBuilder::addView(std::string_view bytes, int byteStride) {
  while (bin_.size() % 4 != 0) bin_.push_back('\0');
  json view = {{"buffer", 0}, {"byteOffset", bin_.size()}, {"byteLength", bytes.size()}};
  if (byteStride > 0) view["byteStride"] = byteStride;
  bin_.append(bytes);
  return push("bufferViews", view);
}

int GltfBuilder::addAccessor(int view, int componentType, size_t count, const std::string& type, const json& extra) {
  json acc = {{"componentType", componentType}, {"count", count}, {"type", type}};
  if (view >= 0) acc["bufferView"] = view;
  for (const auto& [k, v] : extra.items()) acc[k] = v;
  return push("accessors", acc);
}

int GltfBuilder::addFloats(const std::vector<float>& values, const std::string& type) {
  const size_t n = type == "VEC2" ? 2 : type == "VEC3" ? 3 : 4;
  const int view = addView({reinterpret_cast<const char*>(values.data()), values.size() * sizeof(float)});
  json extra = json::object();
  if (n == 3 && !values.empty()) {
    std::vector<float> lo(values.begin(), values.begin() + 3), hi = lo;
    for (size_t i = 0; i < values.size(); ++i) {
      lo[i % 3] = std::min(lo[i % 3], values[i]);
      hi[i % 3] = std::max(hi[i % 3], values[i]);
    }
    extra = {{"min", lo}, {"max", hi}};
  }
  return addAccessor(view, 5126, values.size() / n, type, extra);
}

int GltfBuilder::addIndices(const std::vector<uint32_t>& indices) {
  uint32_t largest = 0;
  for (uint32_t i : indices) largest = std::max(largest, i);
  if (largest < 65536) {
    std::vector<uint16_t> small(indices.begin(), indices.end());
    const int view = addView({reinterpret_cast<const char*>(small.data()), small.size() * 2});
    return addAccessor(view, 5123, indices.size(), "SCALAR");
  }
  const int view = addView({reinterpret_cast<const char*>(indices.data()), indices.size() * 4});
  return addAccessor(view, 5125, indices.size(), "SCALAR");
}

json GltfBuilder::primitive(const MeshArrays& mesh, int material, bool normals, bool uvs) {
  json attributes = {{"POSITION", addFloats(mesh.positions, "VEC3")}};
  if (normals && !mesh.normals.empty()) attributes["NORMAL"] = addFloats(mesh.normals, "VEC3");
  if (uvs && !mesh.uvs.empty()) attributes["TEXCOORD_0"] = addFloats(mesh.uvs, "VEC2");
  json p = {{"attributes", attributes}, {"indices", addIndices(mesh.indices)}};
  if (material >= 0) p["material"] = material;
  return p;
}

int GltfBuilder::addImage(std::string_view encoded, const std::string& mimeType, const std::string& name) {
  json image = {{"bufferView", addView(encoded)}, {"mimeType", mimeType}};
  if (!name.empty()) image["name"] = name;
  return push("images", image);
}

int GltfBuilder::addTexture(int image, int sampler) {
  json t = {{"source", image}};
  if (sampler >= 0) t["sampler"] = sampler;
  return push("textures", t);
}

int GltfBuilder::addMaterial(const json& material) { return push("materials", material); }

int GltfBuilder::addMesh(const json& primitives, const std::string& name) {
  json mesh = {{"primitives", primitives}};
  if (!name.empty()) mesh["name"] = name;
  return push("meshes", mesh);
}

int GltfBuilder::addNode(const json& node) { return push("nodes", node); }

int GltfBuilder::addRootNode(const json& node) {
  const int n = addNode(node);
  doc_["scenes"][0]["nodes"].push_back(n);
  return n;
}

std::string GltfBuilder::glb() const {
  json doc = doc_;
  std::string bin = bin_;
  while (bin.size() % 4 != 0) bin.push_back('\0');
  if (!bin.empty()) doc["buffers"] = json::array({json{{"byteLength", bin.size()}}});
  return packGlb(doc.dump(), bin);
}

std::string GltfBuilder::gltf() const {
  json doc = doc_;
  if (!bin_.empty())
    doc["buffers"] = json::array({json{{"byteLength", bin_.size()},
                                       {"uri", "data:application/octet-stream;base64," + base64(bin_)}}});
  return doc.dump();
}

std::string packGlb(std::string json, std::string bin, int64_t declaredJsonLength) {
  while (json.size() % 4 != 0) json.push_back(' ');
  while (bin.size() % 4 != 0) bin.push_back('\0');
  std::string out = "glTF";
  auto u32 = [&out](uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
  u32(2);
  u32(uint32_t(12 + 8 + json.size() + (bin.empty() ? 0 : 8 + bin.size())));
  u32(declaredJsonLength >= 0 ? uint32_t(declaredJsonLength) : uint32_t(json.size()));
  u32(0x4E4F534A);
  out += json;
  if (!bin.empty()) {
    u32(uint32_t(bin.size()));
    u32(0x004E4942);
    out += bin;
  }
  return out;
}

std::string base64(std::string_view bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t n = uint32_t(uint8_t(bytes[i])) << 16;
    if (i + 1 < bytes.size()) n |= uint32_t(uint8_t(bytes[i + 1])) << 8;
    if (i + 2 < bytes.size()) n |= uint8_t(bytes[i + 2]);
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(n >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[n & 63] : '=';
  }
  return out;
}

std::string solidPng(uint32_t width, uint32_t height, uint8_t r, uint8_t g, uint8_t b, uint8_t a) {
  std::vector<uint8_t> rgba(size_t(width) * height * 4);
  for (size_t i = 0; i < rgba.size(); i += 4) {
    rgba[i] = r;
    rgba[i + 1] = g;
    rgba[i + 2] = b;
    rgba[i + 3] = a;
  }
  const auto png = encodePng(rgba.data(), width, height);
  return {png.begin(), png.end()};
}

std::string checkerJpeg(uint32_t width, uint32_t height) {
  std::vector<uint8_t> rgba(size_t(width) * height * 4);
  for (uint32_t y = 0; y < height; ++y)
    for (uint32_t x = 0; x < width; ++x) {
      const uint8_t v = ((x / 8 + y / 8) % 2) ? 220 : 120;
      uint8_t* p = &rgba[(size_t(y) * width + x) * 4];
      p[0] = v;
      p[1] = uint8_t(v * 0.8);
      p[2] = uint8_t(v * 0.7);
      p[3] = 255;
    }
  const auto jpeg = encodeJpeg(rgba.data(), width, height, 90);
  return {jpeg.begin(), jpeg.end()};
}

std::string pngClaiming(uint32_t width, uint32_t height) {
  std::string png = solidPng(1, 1, 200, 100, 50);
  // IHDR's width and height (big-endian) follow the 8-byte signature and the chunk's length and
  // type; stb reads them without checking the chunk's CRC.
  for (int i = 0; i < 4; ++i) {
    png[16 + size_t(i)] = char((width >> (24 - 8 * i)) & 0xff);
    png[20 + size_t(i)] = char((height >> (24 - 8 * i)) & 0xff);
  }
  return png;
}

std::string corruptPng() {
  std::string png = solidPng(16, 16, 10, 200, 30);
  const size_t idat = png.find("IDAT");
  for (size_t i = idat + 4; i < idat + 16 && i < png.size(); ++i) png[i] = char(0xA5);
  return png;
}

json dracoPrimitive(GltfBuilder& b, const MeshArrays& mesh, int material) {
  draco::TriangleSoupMeshBuilder builder;
  const int faces = int(mesh.triangleCount());
  builder.Start(faces);
  const int pos = builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  const int nrm = builder.AddAttribute(draco::GeometryAttribute::NORMAL, 3, draco::DT_FLOAT32);
  const int uv = builder.AddAttribute(draco::GeometryAttribute::TEX_COORD, 2, draco::DT_FLOAT32);
  for (int f = 0; f < faces; ++f) {
    const uint32_t* t = &mesh.indices[size_t(f) * 3];
    builder.SetAttributeValuesForFace(pos, draco::FaceIndex(f), &mesh.positions[t[0] * 3], &mesh.positions[t[1] * 3],
                                      &mesh.positions[t[2] * 3]);
    builder.SetAttributeValuesForFace(nrm, draco::FaceIndex(f), &mesh.normals[t[0] * 3], &mesh.normals[t[1] * 3],
                                      &mesh.normals[t[2] * 3]);
    builder.SetAttributeValuesForFace(uv, draco::FaceIndex(f), &mesh.uvs[t[0] * 2], &mesh.uvs[t[1] * 2],
                                      &mesh.uvs[t[2] * 2]);
  }
  std::unique_ptr<draco::Mesh> dm = builder.Finalize();
  if (!dm) throw std::runtime_error("draco: cannot build the mesh");
  draco::Encoder encoder;
  encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, 16);
  encoder.SetAttributeQuantization(draco::GeometryAttribute::NORMAL, 12);
  encoder.SetAttributeQuantization(draco::GeometryAttribute::TEX_COORD, 14);
  draco::EncoderBuffer encoded;
  if (!encoder.EncodeMeshToBuffer(*dm, &encoded).ok()) throw std::runtime_error("draco: cannot encode");
  // The decoder's point count is what the accessors must declare.
  draco::DecoderBuffer in;
  in.Init(encoded.data(), encoded.size());
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&in);
  if (!decoded.ok()) throw std::runtime_error("draco: cannot decode what was encoded");
  const size_t points = decoded.value()->num_points(), corners = size_t(decoded.value()->num_faces()) * 3;
  const int view = b.addView({encoded.data(), encoded.size()});
  json attributes = {{"POSITION", b.addAccessor(-1, 5126, points, "VEC3")},
                     {"NORMAL", b.addAccessor(-1, 5126, points, "VEC3")},
                     {"TEXCOORD_0", b.addAccessor(-1, 5126, points, "VEC2")}};
  json ids = {{"POSITION", dm->attribute(pos)->unique_id()},
              {"NORMAL", dm->attribute(nrm)->unique_id()},
              {"TEXCOORD_0", dm->attribute(uv)->unique_id()}};
  json p = {{"attributes", attributes},
            {"indices", b.addAccessor(-1, 5125, corners, "SCALAR")},
            {"extensions", {{"KHR_draco_mesh_compression", {{"bufferView", view}, {"attributes", ids}}}}}};
  if (material >= 0) p["material"] = material;
  auto& doc = b.doc();
  for (const char* key : {"extensionsUsed", "extensionsRequired"}) {
    if (!doc[key].is_array()) doc[key] = json::array();
    doc[key].push_back("KHR_draco_mesh_compression");
  }
  return p;
}

GltfBuilder testScene(const TestSceneOptions& o) {
  GltfBuilder b;
  const uint32_t t = o.textureSize;
  // Images: the sphere's albedo (JPEG checker), a flat normal map, metallic-roughness and
  // occlusion (PNG), and the card's mask (opaque left half, transparent right half).
  const int albedo = b.addImage(checkerJpeg(t, t), "image/jpeg", "skin_albedo");
  const int normal = b.addImage(solidPng(t, t, 128, 128, 255), "image/png", "skin_normal");
  const int mr = b.addImage(solidPng(t, t, 0, 140, 0), "image/png", "skin_metal_rough");
  const int ao = b.addImage(solidPng(t, t, 230, 230, 230), "image/png", "skin_occlusion");
  std::vector<uint8_t> mask(size_t(t) * t * 4);
  for (uint32_t y = 0; y < t; ++y)
    for (uint32_t x = 0; x < t; ++x) {
      uint8_t* p = &mask[(size_t(y) * t + x) * 4];
      p[0] = 60, p[1] = 40, p[2] = 30, p[3] = x < t / 2 ? 255 : 0;
    }
  const auto maskPng = encodePng(mask.data(), t, t);
  const int lashes = b.addImage({reinterpret_cast<const char*>(maskPng.data()), maskPng.size()}, "image/png", "lashes");
  b.doc()["samplers"] = json::array({json{{"wrapS", 33071}, {"wrapT", 33648}}});

  const int skin = b.addMaterial(
      {{"name", "Skin"},
       {"pbrMetallicRoughness",
        {{"baseColorFactor", {1.0, 0.8, 0.7, 1.0}},
         {"baseColorTexture", {{"index", b.addTexture(albedo, 0)}}},
         {"metallicFactor", 0.0},
         {"roughnessFactor", 0.45},
         {"metallicRoughnessTexture", {{"index", b.addTexture(mr)}}}}},
       {"normalTexture", {{"index", b.addTexture(normal)}, {"scale", 0.8}}},
       {"occlusionTexture", {{"index", b.addTexture(ao)}, {"strength", 0.5}}},
       {"extras", {{"skin", true}}}});
  const int plastic = b.addMaterial({{"name", "Plastic"},
                                     {"pbrMetallicRoughness",
                                      {{"baseColorFactor", {0.2, 0.4, 0.9, 1.0}},
                                       {"metallicFactor", 0.1},
                                       {"roughnessFactor", 0.6}}},
                                     {"extras", {{"skin", false}}}});
  const int lashMaterial = b.addMaterial({{"name", "Lashes"},
                                  {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", b.addTexture(lashes)}}},
                                                            {"metallicFactor", 0.0}}},
                                  {"alphaMode", "MASK"},
                                  {"alphaCutoff", 0.4},
                                  {"doubleSided", true}});

  const MeshArrays sphere = uvSphere(o.sphereSegments, o.sphereRings, 0.08f);
  const json spherePrim = o.draco ? dracoPrimitive(b, sphere, skin) : b.primitive(sphere, skin);
  const int sphereMesh = b.addMesh(json::array({spherePrim}), "Sphere");
  const int cubeMesh = b.addMesh(json::array({b.primitive(cube(0.05f), plastic)}), "Cube");
  const int cardMesh = b.addMesh(json::array({b.primitive(card(0.1f, 0.15f), lashMaterial)}), "Card");

  b.addRootNode({{"name", "sphere"}, {"mesh", sphereMesh}, {"translation", {-0.1, 0.0, 0.0}}});
  // The cube under a parent: parent translates and rotates 90 degrees about Y, the child
  // scales by 2 with a matrix.
  const int cubeNode = b.addNode({{"name", "cube"}, {"mesh", cubeMesh},
                                  {"matrix", {2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 1}}});
  b.addRootNode({{"name", "cube parent"}, {"children", {cubeNode}}, {"translation", {0.0, 0.2, 0.0}},
                 {"rotation", {0.0, 0.7071068, 0.0, 0.7071068}}});
  b.addRootNode({{"name", "card"}, {"mesh", cardMesh}, {"translation", {0.15, 0.0, 0.05}}});
  return b;
}

std::string testSceneGlb(const TestSceneOptions& o) { return testScene(o).glb(); }

std::string corruptDracoSceneGlb() {
  TestSceneOptions o;
  o.draco = true;
  GltfBuilder b = testScene(o);
  const int view = b.doc()["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["bufferView"];
  const size_t at = b.doc()["bufferViews"][view]["byteOffset"];
  for (size_t i = 0; i < 24; ++i) b.bin()[at + i] = char(0x5A);
  return b.glb();
}

}  // namespace sss::test
