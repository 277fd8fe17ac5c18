// Scene data: asset verification, the head glTF loader (real file, hand-made and corrupted
// files), procedural meshes, mesh post-processing and image loading.
//
// Tests that need the real assets read them from resolveAssetDir(std::nullopt) and fail, not
// skip, when they are missing: a build that cannot see the head is not a working build.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <string>

#include "scene/assets.h"
#include "scene/gltf_loader.h"
#include "scene/mesh.h"
#include "scene/procedural.h"

namespace sss::embedded {
std::string_view teapot_js();  // built into sss_scene from teapot.js
}

namespace fs = std::filesystem;

namespace {

fs::path assetDir() { return sss::resolveAssetDir(std::nullopt); }
fs::path headPath() { return assetDir() / "LeePerrySmith" / "LeePerrySmith.glb"; }

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void writeFile(const fs::path& p, std::string_view bytes) {
  std::ofstream out(p, std::ios::binary);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

// A fresh directory under the system temp folder, removed with the object.
class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    const auto* info = testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() / ("sss_scene_test_" + std::to_string(::getpid()) + "_" +
                                         info->name() + "_" + std::to_string(counter++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// Copies the real asset folder into `dir` (so one file can then be broken).
void copyAssets(const fs::path& dir) {
  for (const sss::AssetFile& a : sss::requiredAssets()) {
    const fs::path dst = dir / fs::path(a.relativePath);
    fs::create_directories(dst.parent_path());
    fs::copy_file(assetDir() / fs::path(a.relativePath), dst);
    fs::permissions(dst, fs::perms::owner_read | fs::perms::owner_write);
  }
}

std::string expectAssetError(const fs::path& dir) {
  try {
    sss::verifyAssets(dir);
  } catch (const sss::AssetError& e) {
    return e.what();
  }
  ADD_FAILURE() << "verifyAssets(" << dir << ") did not throw";
  return {};
}

const sss::AssetFile& asset(std::string_view fileName) {
  for (const sss::AssetFile& a : sss::requiredAssets()) {
    if (fs::path(a.relativePath).filename() == fileName) return a;
  }
  throw std::logic_error("no asset " + std::string(fileName));
}

// ---- Asset folder ---------------------------------------------------------------------------

TEST(SceneAssetsTest, Sha256KnownVectors) {
  EXPECT_EQ(sss::sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sss::sha256Hex("abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  TempDir tmp;
  const std::string big(200000, 'x');  // more than one read chunk
  writeFile(tmp.path() / "big.bin", big);
  EXPECT_EQ(sss::sha256OfFile(tmp.path() / "big.bin"), sss::sha256Hex(big));
  EXPECT_THROW(sss::sha256OfFile(tmp.path() / "absent.bin"), sss::AssetError);
}

TEST(SceneAssetsTest, ResolveOrder) {
  const char* saved = std::getenv("SSS_ASSET_DIR");
  const std::optional<std::string> restore =
      saved ? std::optional<std::string>(saved) : std::nullopt;

  ::setenv("SSS_ASSET_DIR", "/from/env", 1);
  EXPECT_EQ(sss::resolveAssetDir(fs::path("/from/flag")), fs::path("/from/flag"));
  EXPECT_EQ(sss::resolveAssetDir(std::nullopt), fs::path("/from/env"));
  ::unsetenv("SSS_ASSET_DIR");
  const fs::path fallback = sss::resolveAssetDir(std::nullopt);
  EXPECT_FALSE(fallback.empty());
  EXPECT_NE(fallback, fs::path("/from/env"));

  if (restore) ::setenv("SSS_ASSET_DIR", restore->c_str(), 1);
}

TEST(SceneAssetsTest, RealFolderVerifies) {
  EXPECT_NO_THROW(sss::verifyAssets(assetDir())) << "asset folder: " << assetDir();
  ASSERT_EQ(sss::requiredAssets().size(), 5u);
  for (const sss::AssetFile& a : sss::requiredAssets()) {
    EXPECT_EQ(a.sha256.size(), 64u) << a.relativePath;
    EXPECT_EQ(sss::sha256OfFile(assetDir() / fs::path(a.relativePath)), a.sha256);
  }
}

TEST(SceneAssetsTest, MissingFileIsNamed) {
  TempDir tmp;
  copyAssets(tmp.path());
  const sss::AssetFile& spec = asset("Map-SPEC.jpg");
  fs::remove(tmp.path() / fs::path(spec.relativePath));
  const std::string msg = expectAssetError(tmp.path());
  EXPECT_NE(msg.find("Map-SPEC.jpg"), std::string::npos) << msg;
  EXPECT_NE(msg.find("missing"), std::string::npos) << msg;
  EXPECT_NE(msg.find(spec.sha256), std::string::npos) << msg;
  EXPECT_NE(msg.find("SSS_ASSET_DIR"), std::string::npos) << msg;
  EXPECT_NE(msg.find(".ci/setup"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("Map-COL.jpg"), std::string::npos) << "intact files are not blamed: " << msg;
}

TEST(SceneAssetsTest, CorruptedFileIsNamed) {
  TempDir tmp;
  copyAssets(tmp.path());
  const sss::AssetFile& col = asset("Map-COL.jpg");
  const fs::path file = tmp.path() / fs::path(col.relativePath);
  std::string bytes = readFile(file);
  bytes[bytes.size() / 2] ^= 0x01;  // one flipped bit
  writeFile(file, bytes);
  const std::string msg = expectAssetError(tmp.path());
  EXPECT_NE(msg.find("Map-COL.jpg"), std::string::npos) << msg;
  EXPECT_NE(msg.find(col.sha256), std::string::npos) << msg;
  EXPECT_NE(msg.find(sss::sha256Hex(bytes)), std::string::npos) << "actual hash: " << msg;
  EXPECT_NE(msg.find("SSS_ASSET_DIR"), std::string::npos) << msg;
}

TEST(SceneAssetsTest, EmptyFolderListsEveryFile) {
  TempDir tmp;
  const std::string msg = expectAssetError(tmp.path());
  for (const sss::AssetFile& a : sss::requiredAssets()) {
    EXPECT_NE(msg.find(fs::path(a.relativePath).filename().string()), std::string::npos) << msg;
  }
}

// ---- Images ---------------------------------------------------------------------------------

TEST(SceneImageTest, LoadsAlbedo) {
  const sss::ImageData img = sss::loadImage(assetDir() / "LeePerrySmith" / "Map-COL.jpg");
  EXPECT_EQ(img.width, 1024u);
  EXPECT_EQ(img.height, 1024u);
  ASSERT_EQ(img.rgba.size(), size_t(1024) * 1024 * 4);
  EXPECT_EQ(img.rgba[3], 255);  // JPEG has no alpha: expanded to opaque
}

TEST(SceneImageTest, ErrorsNameTheFile) {
  TempDir tmp;
  const fs::path bogus = tmp.path() / "not-an-image.jpg";
  writeFile(bogus, "definitely not a JPEG");
  try {
    sss::loadImage(bogus);
    ADD_FAILURE() << "decoded garbage";
  } catch (const sss::AssetError& e) {
    EXPECT_NE(std::string(e.what()).find("not-an-image.jpg"), std::string::npos) << e.what();
  }
  try {
    sss::loadImage(tmp.path() / "absent.png");
    ADD_FAILURE() << "loaded a missing file";
  } catch (const sss::AssetError& e) {
    EXPECT_NE(std::string(e.what()).find("absent.png"), std::string::npos) << e.what();
  }
}

// ---- The head ---------------------------------------------------------------------------------

void expectValidMesh(const sss::MeshData& m) {
  ASSERT_FALSE(m.vertices.empty());
  ASSERT_FALSE(m.indices.empty());
  ASSERT_EQ(m.indices.size() % 3, 0u);
  for (uint32_t i : m.indices) ASSERT_LT(i, m.vertices.size());
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const sss::Vertex& v : m.vertices) {
    lo = glm::min(lo, v.position);
    hi = glm::max(hi, v.position);
  }
  EXPECT_EQ(m.boundsMin, lo);
  EXPECT_EQ(m.boundsMax, hi);
}

// Unit normals, unit tangents orthogonal to them, w = +-1.
void expectOrthonormalFrames(const sss::MeshData& m) {
  size_t bad = 0;
  for (const sss::Vertex& v : m.vertices) {
    const glm::vec3 t(v.tangent);
    const bool ok =
        std::abs(glm::length(v.normal) - 1.0f) < 1e-3f && std::abs(glm::length(t) - 1.0f) < 1e-3f &&
        std::abs(glm::dot(t, v.normal)) < 1e-3f && (v.tangent.w == 1.0f || v.tangent.w == -1.0f);
    if (!ok && bad++ < 5) {
      ADD_FAILURE() << "bad frame: n=(" << v.normal.x << "," << v.normal.y << "," << v.normal.z
                    << ") t=(" << t.x << "," << t.y << "," << t.z << "," << v.tangent.w << ")";
    }
  }
  EXPECT_EQ(bad, 0u);
}

// Fraction of vertices whose normal points away from `centre`.
double outwardFraction(const sss::MeshData& m, glm::vec3 centre) {
  size_t out = 0;
  for (const sss::Vertex& v : m.vertices) out += glm::dot(v.normal, v.position - centre) > 0.0f;
  return double(out) / double(m.vertices.size());
}

// Fraction of triangles whose counter-clockwise face normal agrees with their vertex normals.
double windingAgreement(const sss::MeshData& m) {
  size_t agree = 0;
  for (size_t t = 0; t < m.indices.size(); t += 3) {
    const sss::Vertex& a = m.vertices[m.indices[t]];
    const sss::Vertex& b = m.vertices[m.indices[t + 1]];
    const sss::Vertex& c = m.vertices[m.indices[t + 2]];
    const glm::vec3 fn = glm::cross(b.position - a.position, c.position - a.position);
    agree += glm::dot(fn, a.normal + b.normal + c.normal) > 0.0f;
  }
  return double(agree) / double(m.indices.size() / 3);
}

// Signed volume (divergence theorem): positive when counter-clockwise faces point outward.
double signedVolume(const sss::MeshData& m) {
  double vol = 0.0;
  for (size_t t = 0; t < m.indices.size(); t += 3) {
    const glm::dvec3 a = m.vertices[m.indices[t]].position;
    const glm::dvec3 b = m.vertices[m.indices[t + 1]].position;
    const glm::dvec3 c = m.vertices[m.indices[t + 2]].position;
    vol += glm::dot(a, glm::cross(b, c)) / 6.0;
  }
  return vol;
}

// Edges used by exactly one triangle, after welding vertices with identical positions.
size_t boundaryEdges(const sss::MeshData& m) {
  std::map<std::tuple<float, float, float>, uint32_t> ids;
  auto id = [&](uint32_t i) {
    const glm::vec3 p = m.vertices[i].position;
    return ids.try_emplace({p.x, p.y, p.z}, uint32_t(ids.size())).first->second;
  };
  std::map<std::pair<uint32_t, uint32_t>, int> edges;
  for (size_t t = 0; t < m.indices.size(); t += 3) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = id(m.indices[t + k]), b = id(m.indices[t + (k + 1) % 3]);
      if (a != b) ++edges[{std::min(a, b), std::max(a, b)}];
    }
  }
  size_t boundary = 0;
  for (const auto& [e, n] : edges) boundary += n == 1;
  return boundary;
}

TEST(SceneHeadTest, LoadsWithExpectedCountsAndBounds) {
  const sss::MeshData head = sss::loadGltfMesh(headPath());
  EXPECT_EQ(head.vertices.size(), 9279u);
  EXPECT_EQ(head.indices.size(), 17684u * 3);
  expectValidMesh(head);
  EXPECT_NEAR(head.boundsMin.x, -4.276, 0.01);
  EXPECT_NEAR(head.boundsMax.x, 4.276, 0.01);
  EXPECT_NEAR(head.boundsMin.y, -3.973, 0.01);
  EXPECT_NEAR(head.boundsMax.y, 3.973, 0.01);
  EXPECT_NEAR(head.boundsMin.z, -2.590, 0.01);
  EXPECT_NEAR(head.boundsMax.z, 2.590, 0.01);
  for (const sss::Vertex& v : head.vertices) {
    ASSERT_GE(v.uv.x, 0.0f);
    ASSERT_LE(v.uv.x, 1.0f);
    ASSERT_GE(v.uv.y, 0.0f);
    ASSERT_LE(v.uv.y, 1.0f);
  }
}

TEST(SceneHeadTest, TangentFramesAreOrthonormal) {
  const sss::MeshData head = sss::loadGltfMesh(headPath());
  expectOrthonormalFrames(head);
}

TEST(SceneHeadTest, WindingMatchesFileNormals) {
  // Counter-clockwise front faces: the file's normals agree with the triangles' winding.
  const sss::MeshData head = sss::loadGltfMesh(headPath());
  EXPECT_GT(windingAgreement(head), 0.999);
  EXPECT_GT(signedVolume(head), 0.0);
}

TEST(SceneHeadTest, FaceLooksTowardPlusZ) {
  // The nose tip is the most forward point: on the symmetry plane (x ~ 0), with a normal along
  // +Z, and the region near it is narrow (a nose, not the broad back of the skull). The scan is
  // also much denser on the face than behind it.
  const sss::MeshData head = sss::loadGltfMesh(headPath());
  const sss::Vertex* tip = &head.vertices[0];
  for (const sss::Vertex& v : head.vertices) {
    if (v.position.z > tip->position.z) tip = &v;
  }
  EXPECT_LT(std::abs(tip->position.x), 0.25f);
  EXPECT_GT(tip->normal.z, 0.9f);
  EXPECT_NEAR(tip->uv.x, 0.5f, 0.02f);  // the UV layout is mirrored about u = 0.5
  float xMin = 1e9f, xMax = -1e9f;
  size_t front = 0;
  for (const sss::Vertex& v : head.vertices) {
    if (v.position.z > head.boundsMax.z - 0.4f) {
      xMin = std::min(xMin, v.position.x);
      xMax = std::max(xMax, v.position.x);
    }
    front += v.position.z > 0.0f;
  }
  EXPECT_LT(xMax - xMin, 1.0f) << "the forward-most region should be the nose";
  EXPECT_GT(front, 3 * (head.vertices.size() - front));
  // And +Y is up: the top of the skull faces up.
  const sss::Vertex* top = &head.vertices[0];
  for (const sss::Vertex& v : head.vertices) {
    if (v.position.y > top->position.y) top = &v;
  }
  EXPECT_GT(top->normal.y, 0.9f);
}

TEST(SceneHeadTest, UvsPutImageBottomAtVZero) {
  // The head's UVs follow the OpenGL / three.js convention for its external textures: v = 0 is
  // the *bottom* row of Map-COL.jpg (three.js loads them with flipY). The top of the skull, at
  // the top of the albedo image, has v near 1; the eyes (about 27% down the image) are above the
  // nose only with v read bottom-up. The renderer addressing images top row first therefore
  // flips the images' rows at load (renderer.cpp), as three.js does on upload.
  const sss::MeshData head = sss::loadGltfMesh(headPath());
  const sss::Vertex* top = &head.vertices[0];
  for (const sss::Vertex& v : head.vertices) {
    if (v.position.y > top->position.y) top = &v;
  }
  EXPECT_GT(top->uv.y, 0.9f);
  auto nearestUv = [&](glm::vec2 uv) {
    const sss::Vertex* best = &head.vertices[0];
    for (const sss::Vertex& v : head.vertices) {
      if (glm::distance(v.uv, uv) < glm::distance(best->uv, uv)) best = &v;
    }
    return best;
  };
  const float noseY = 1.1f;
  EXPECT_GT(nearestUv({0.41f, 1.0f - 0.27f})->position.y, noseY);  // eye, read bottom-up
  EXPECT_LT(nearestUv({0.41f, 0.27f})->position.y, noseY);         // read top-down: below it

}

// ---- Hand-made glTF binaries ----------------------------------------------------------------

// Packs a JSON document and a binary chunk into a .glb (both padded to 4 bytes).
std::string makeGlb(std::string json, std::string bin) {
  while (json.size() % 4 != 0) json.push_back(' ');
  while (bin.size() % 4 != 0) bin.push_back('\0');
  std::string out;
  auto u32 = [&out](uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
  const bool hasBin = !bin.empty();
  out = "glTF";
  u32(2);
  u32(uint32_t(12 + 8 + json.size() + (hasBin ? 8 + bin.size() : 0)));
  u32(uint32_t(json.size()));
  u32(0x4E4F534A);  // JSON
  out += json;
  if (hasBin) {
    u32(uint32_t(bin.size()));
    u32(0x004E4942);  // BIN
    out += bin;
  }
  return out;
}

template <typename T>
void append(std::string& bin, std::initializer_list<T> values) {
  for (T v : values) bin.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

// One unit quad in z = 0 (two triangles, counter-clockwise seen from +Z) with UVs and normals.
// json() builds the document; its arguments replace the node list, the primitive's attributes,
// the index accessor and the POSITION count, so each test can break one thing.
struct QuadGlb {
  std::string bin;
  size_t posOffset = 0, uvOffset = 0, nrmOffset = 0, idxOffset = 0;
  QuadGlb() {
    posOffset = bin.size();
    append<float>(bin, {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0});
    uvOffset = bin.size();
    append<float>(bin, {0, 1, 1, 1, 1, 0, 0, 0});
    nrmOffset = bin.size();
    append<float>(bin, {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1});
    idxOffset = bin.size();
    append<uint16_t>(bin, {0, 1, 2, 0, 2, 3});
  }
  std::string json(const std::string& node = R"({"mesh":0})",
                   const std::string& attributes = R"("POSITION":0,"TEXCOORD_0":1,"NORMAL":2)",
                   const std::string& indexAccessor = "", int vertexCount = 4) const {
    const std::string idx =
        indexAccessor.empty() ? R"({"bufferView":3,"componentType":5123,"count":6,"type":"SCALAR"})"
                              : indexAccessor;
    return std::string(R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],)") +
           R"("nodes":[)" + node + "]," + R"("meshes":[{"primitives":[{"attributes":{)" +
           attributes + R"(},"indices":3}]}],)" + R"("buffers":[{"byteLength":)" +
           std::to_string(bin.size()) + "}]," +
           R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},)" +
           R"({"buffer":0,"byteOffset":48,"byteLength":32},)" +
           R"({"buffer":0,"byteOffset":80,"byteLength":48},)" +
           R"({"buffer":0,"byteOffset":128,"byteLength":12}],)" + R"("accessors":[)" +
           R"({"bufferView":0,"componentType":5126,"count":)" + std::to_string(vertexCount) +
           R"(,"type":"VEC3"},)" +
           R"({"bufferView":1,"componentType":5126,"count":4,"type":"VEC2"},)" +
           R"({"bufferView":2,"componentType":5126,"count":4,"type":"VEC3"},)" + idx + "]}";
  }
  std::string glb(const std::string& json) const { return makeGlb(json, bin); }
};

std::string assetErrorOf(std::string_view bytes) {
  try {
    sss::loadGltfMeshFromMemory(bytes, "test.glb");
  } catch (const sss::AssetError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no AssetError";
  return {};
}

TEST(SceneGltfTest, LoadsHandMadeQuad) {
  const QuadGlb q;
  const sss::MeshData m = sss::loadGltfMeshFromMemory(q.glb(q.json()), "quad.glb");
  ASSERT_EQ(m.vertices.size(), 4u);
  ASSERT_EQ(m.indices.size(), 6u);
  expectValidMesh(m);
  expectOrthonormalFrames(m);
  // u grows along +X and v along -Y (UVs as in the buffer), so T = +X, and w * cross(N, T) =
  // dP/dv = -Y gives w = -1 with N = +Z.
  EXPECT_NEAR(m.vertices[0].tangent.x, 1.0f, 1e-5f);
  EXPECT_EQ(m.vertices[0].tangent.w, -1.0f);
  EXPECT_EQ(windingAgreement(m), 1.0);
}

TEST(SceneGltfTest, AppliesNodeTransforms) {
  const QuadGlb q;
  // Translate by (10, 0, 0) and scale x by 2: positions move, normals stay +Z.
  const sss::MeshData m = sss::loadGltfMeshFromMemory(
      q.glb(q.json(R"({"mesh":0,"translation":[10,0,0],"scale":[2,1,1]})")), "trs.glb");
  EXPECT_FLOAT_EQ(m.boundsMin.x, 10.0f);
  EXPECT_FLOAT_EQ(m.boundsMax.x, 12.0f);
  EXPECT_NEAR(m.vertices[0].normal.z, 1.0f, 1e-6f);

  // A parent rotating 90 degrees about Y (quaternion x,y,z,w) turns +Z normals into +X.
  const std::string nested = R"({"children":[1],"rotation":[0,0.7071068,0,0.7071068]},{"mesh":0})";
  const sss::MeshData r = sss::loadGltfMeshFromMemory(q.glb(q.json(nested)), "nested.glb");
  EXPECT_NEAR(r.vertices[0].normal.x, 1.0f, 1e-5f);
  EXPECT_EQ(windingAgreement(r), 1.0);

  // A column-major matrix: uniform scale 3.
  const sss::MeshData s = sss::loadGltfMeshFromMemory(
      q.glb(q.json(R"({"mesh":0,"matrix":[3,0,0,0, 0,3,0,0, 0,0,3,0, 0,0,0,1]})")), "m.glb");
  EXPECT_FLOAT_EQ(s.boundsMax.y, 3.0f);
}

TEST(SceneGltfTest, MirroringKeepsFrontFacesCounterClockwise) {
  const QuadGlb q;
  const sss::MeshData m =
      sss::loadGltfMeshFromMemory(q.glb(q.json(R"({"mesh":0,"scale":[1,1,-1]})")), "mirror.glb");
  EXPECT_NEAR(m.vertices[0].normal.z, -1.0f, 1e-6f);
  EXPECT_EQ(windingAgreement(m), 1.0);
}

TEST(SceneGltfTest, ComputesMissingNormals) {
  const QuadGlb q;
  const sss::MeshData m = sss::loadGltfMeshFromMemory(
      q.glb(q.json(R"({"mesh":0})", R"("POSITION":0,"TEXCOORD_0":1)")), "nonormals.glb");
  for (const sss::Vertex& v : m.vertices) EXPECT_NEAR(v.normal.z, 1.0f, 1e-6f);
}

TEST(SceneGltfTest, ReadsByteIndices) {
  QuadGlb q;
  const size_t u8Offset = q.bin.size();
  append<uint8_t>(q.bin, {0, 1, 2, 0, 2, 3});
  std::string json = q.json();
  // Point the index accessor at a fifth buffer view holding the bytes.
  const std::string views = R"({"buffer":0,"byteOffset":128,"byteLength":12}])";
  json.replace(json.find(views), views.size(),
               R"({"buffer":0,"byteOffset":128,"byteLength":12},{"buffer":0,"byteOffset":)" +
                   std::to_string(u8Offset) + R"(,"byteLength":6}])");
  const std::string idx = R"({"bufferView":3,"componentType":5123,"count":6,"type":"SCALAR"})";
  json.replace(json.find(idx), idx.size(),
               R"({"bufferView":4,"componentType":5121,"count":6,"type":"SCALAR"})");
  const sss::MeshData m = sss::loadGltfMeshFromMemory(q.glb(json), "u8.glb");
  EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
}

TEST(SceneGltfTest, RejectsInvalidReferences) {
  const QuadGlb q;
  struct Case {
    std::string json, expect;
  };
  const std::vector<Case> cases = {
      // An index past the vertex count (only 3 vertices declared, index 3 used).
      {q.json(R"({"mesh":0})", R"("POSITION":0,"TEXCOORD_0":1,"NORMAL":2)", "", 3), "count"},
      // An accessor that reads past its buffer view.
      {q.json(R"({"mesh":0})", R"("POSITION":0,"TEXCOORD_0":1,"NORMAL":2)", "", 5), "POSITION"},
      // Indices of a float type.
      {q.json(R"({"mesh":0})", R"("POSITION":0,"TEXCOORD_0":1,"NORMAL":2)",
              R"({"bufferView":3,"componentType":5126,"count":3,"type":"SCALAR"})"),
       "indices"},
      // Index count not a multiple of three.
      {q.json(R"({"mesh":0})", R"("POSITION":0,"TEXCOORD_0":1,"NORMAL":2)",
              R"({"bufferView":3,"componentType":5123,"count":5,"type":"SCALAR"})"),
       "indices"},
      // Missing UVs.
      {q.json(R"({"mesh":0})", R"("POSITION":0,"NORMAL":2)"), "TEXCOORD_0"},
      // Missing positions.
      {q.json(R"({"mesh":0})", R"("TEXCOORD_0":1,"NORMAL":2)"), "POSITION"},
      // Accessor index out of range.
      {q.json(R"({"mesh":0})", R"("POSITION":9,"TEXCOORD_0":1,"NORMAL":2)"), "POSITION"},
      // Mesh index out of range.
      {q.json(R"({"mesh":7})"), "mesh"},
      // A node cycle.
      {q.json(R"({"mesh":0,"children":[1]},{"children":[0]})"), "node"},
      // A node that is its own child.
      {q.json(R"({"mesh":0,"children":[0]})"), "node"},
      // A malformed matrix.
      {q.json(R"({"mesh":0,"matrix":[1,0,0]})"), "matrix"},
      // No mesh in the scene.
      {q.json(R"({})"), "no triangle mesh"},
  };
  for (const Case& c : cases) {
    const std::string msg = assetErrorOf(q.glb(c.json));
    EXPECT_NE(msg.find("test.glb"), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.expect), std::string::npos) << "want '" << c.expect << "' in: " << msg;
  }
}

TEST(SceneGltfTest, RejectsIndexPastVertexCount) {
  QuadGlb q;
  const uint16_t nine = 9;
  std::memcpy(&q.bin[q.idxOffset + 5 * 2], &nine, 2);  // the last index of the quad
  const std::string msg = assetErrorOf(q.glb(q.json()));
  EXPECT_NE(msg.find("index 9"), std::string::npos) << msg;
  EXPECT_NE(msg.find("vertex count 4"), std::string::npos) << msg;
}

TEST(SceneGltfTest, MissingFileIsNamed) {
  try {
    sss::loadGltfMesh("/nonexistent/dir/head.glb");
    ADD_FAILURE() << "loaded a missing file";
  } catch (const sss::AssetError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/head.glb"), std::string::npos);
  }
}

TEST(SceneGltfTest, RefusesExternalBuffers) {
  // A buffer URI must never make the loader read a file.
  QuadGlb q;
  std::string json = q.json();
  const std::string buffers = R"("buffers":[{"byteLength":)" + std::to_string(q.bin.size()) + "}]";
  json.replace(json.find(buffers), buffers.size(),
               R"("buffers":[{"byteLength":16,"uri":"/etc/passwd"}])");
  const std::string msg = assetErrorOf(makeGlb(json, ""));
  EXPECT_FALSE(msg.empty());
}

TEST(SceneGltfTest, RejectsDeepJsonNesting) {
  // tinygltf converts "extras" recursively: very deep nesting would overflow the stack inside the
  // library, so the loader refuses it up front. Brackets inside strings do not count.
  const QuadGlb q;
  const std::string asset = R"({"asset":{"version":"2.0"})";
  std::string deep = q.json();
  deep.replace(0, asset.size(),
               R"({"asset":{"version":"2.0","extras":)" + std::string(100000, '[') +
                   std::string(100000, ']') + "}");
  const std::string msg = assetErrorOf(q.glb(deep));
  EXPECT_NE(msg.find("nested"), std::string::npos) << msg.substr(0, 200);

  std::string quoted = q.json();
  quoted.replace(0, asset.size(),
                 R"({"asset":{"version":"2.0","extras":")" + std::string(1000, '[') + R"("})");
  EXPECT_NO_THROW(sss::loadGltfMeshFromMemory(q.glb(quoted), "quoted.glb"));
}

TEST(SceneGltfTest, TruncatedHeadThrowsAssetError) {
  const std::string bytes = readFile(headPath());
  ASSERT_EQ(bytes.size(), 404976u) << "cannot read the head at " << headPath();
  for (size_t len : {size_t(0), size_t(3), size_t(12), size_t(19), size_t(20), size_t(100),
                     size_t(1000), bytes.size() / 2, bytes.size() - 4, bytes.size() - 1}) {
    EXPECT_THROW(sss::loadGltfMeshFromMemory(std::string_view(bytes).substr(0, len), "cut.glb"),
                 sss::AssetError)
        << "truncated to " << len;
  }
}

TEST(SceneGltfTest, CorruptedHeadNeverCrashes) {
  // Random byte flips, concentrated on the JSON chunk where they change structure. Each result
  // is either an AssetError or a mesh that is internally valid; anything else fails.
  const std::string original = readFile(headPath());
  ASSERT_EQ(original.size(), 404976u) << "cannot read the head at " << headPath();
  uint32_t jsonLength = 0;
  std::memcpy(&jsonLength, original.data() + 12, 4);
  std::mt19937 rng(20240611);
  int errors = 0, loaded = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::string bytes = original;
    const int flips = 1 + int(rng() % 8);
    for (int f = 0; f < flips; ++f) {
      const size_t limit = trial % 3 == 0 ? bytes.size() : size_t(20 + jsonLength);
      const size_t at = rng() % limit;
      bytes[at] = char(bytes[at] ^ (1 << (rng() % 8)));
    }
    try {
      const sss::MeshData m = sss::loadGltfMeshFromMemory(bytes, "flipped.glb");
      ++loaded;
      for (uint32_t i : m.indices) ASSERT_LT(i, m.vertices.size()) << "trial " << trial;
    } catch (const sss::AssetError&) {
      ++errors;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "trial " << trial << ": non-AssetError exception: " << e.what();
    }
  }
  EXPECT_GT(errors, 0);
  RecordProperty("loaded", loaded);
  RecordProperty("errors", errors);
}

// ---- Procedural meshes --------------------------------------------------------------------

TEST(SceneProceduralTest, UvSphere) {
  const sss::MeshData s = sss::makeUvSphere(32, 16);
  expectValidMesh(s);
  expectOrthonormalFrames(s);
  EXPECT_EQ(s.indices.size() / 3, size_t(2 * 32 * (16 - 1)));  // one triangle per pole cell
  for (const sss::Vertex& v : s.vertices) {
    ASSERT_NEAR(glm::length(v.position), 1.0f, 1e-5f);
    ASSERT_GT(glm::dot(v.normal, v.position), 0.999f);
  }
  EXPECT_EQ(windingAgreement(s), 1.0);
  EXPECT_EQ(boundaryEdges(s), 0u);  // closed once the seam and pole copies are welded
  EXPECT_NEAR(signedVolume(s), 4.0 / 3.0 * 3.14159265, 0.1);
  EXPECT_NEAR(s.boundsMin.y, -1.0f, 1e-6f);
  EXPECT_NEAR(s.boundsMax.y, 1.0f, 1e-6f);
  EXPECT_THROW(sss::makeUvSphere(2, 16), std::invalid_argument);
}

TEST(SceneProceduralTest, Teapot) {
  const sss::MeshData t = sss::makeTeapot();
  expectValidMesh(t);
  expectOrthonormalFrames(t);
  EXPECT_EQ(t.vertices.size(), 792u);
  EXPECT_EQ(t.indices.size() / 3, 992u);
  float radius = 0.0f;
  for (const sss::Vertex& v : t.vertices) radius = std::max(radius, glm::length(v.position));
  EXPECT_NEAR(radius, 1.0f, 1e-5f);
  EXPECT_NEAR(t.boundsMin.x + t.boundsMax.x, 0.0f, 1e-5f);  // centred
  EXPECT_NEAR(t.boundsMin.y + t.boundsMax.y, 0.0f, 1e-5f);
  EXPECT_NEAR(t.boundsMin.z + t.boundsMax.z, 0.0f, 1e-5f);
  EXPECT_GT(signedVolume(t), 0.0);
  EXPECT_GT(windingAgreement(t), 0.98);
  EXPECT_GT(outwardFraction(t, glm::vec3(0.0f)), 0.7);  // handle and spout inner sides excepted
  // The lid knob is on top (+Y).
  const sss::Vertex* top = &t.vertices[0];
  for (const sss::Vertex& v : t.vertices) {
    if (v.position.y > top->position.y) top = &v;
  }
  EXPECT_GT(top->normal.y, 0.9f);
  // Closed-ish: only the few open rims (spout mouth, lid gap, bottom) have boundary edges.
  EXPECT_LT(boundaryEdges(t), t.indices.size() / 3 / 10);
}

TEST(SceneProceduralTest, TeapotWindingIsNormalised) {
  // The same teapot with every cell reversed must come out with the same outward winding.
  const std::string_view js = sss::embedded::teapot_js();
  const size_t cellsAt = js.find("exports.cells");
  ASSERT_NE(cellsAt, std::string_view::npos);
  const size_t open = js.find('[', cellsAt);
  const size_t close = js.rfind(']');
  nlohmann::json cells = nlohmann::json::parse(js.substr(open, close - open + 1));
  for (auto& c : cells) std::swap(c[1], c[2]);
  const std::string reversed =
      std::string(js.substr(0, open)) + cells.dump() + std::string(js.substr(close + 1));
  const sss::MeshData a = sss::makeTeapot();
  const sss::MeshData b = sss::parseTeapotJs(reversed);
  ASSERT_EQ(a.indices.size(), b.indices.size());
  EXPECT_GT(signedVolume(b), 0.0);
  EXPECT_NEAR(signedVolume(a), signedVolume(b), 1e-9);
  for (size_t i = 0; i < a.vertices.size(); ++i) {
    ASSERT_NEAR(glm::dot(a.vertices[i].normal, b.vertices[i].normal), 1.0f, 1e-5f) << i;
  }
}

TEST(SceneProceduralTest, TeapotParserRejectsBadInput) {
  const char* bad[] = {
      "",
      "exports.positions=[[0,0,0],[1,0,0],[0,1,0]];",                              // no cells
      "exports.positions=[[0,0,0],[1,0,0],[0,1,0]];exports.cells=[[0,1,3]];",      // bad index
      "exports.positions=[[0,0,0],[1,0,0],[0,1,0]];exports.cells=[[0,1,-1]];",     // negative
      "exports.positions=[[0,0],[1,0,0],[0,1,0]];exports.cells=[[0,1,2]];",        // 2 coords
      "exports.positions=[[0,0,0],[1,0,0],[0,1,0]];exports.cells=[[0,1,2]",        // unterminated
      "exports.positions=[[0,0,0],[1,0,0],[0,1,0]];exports.cells=[[0,1,2.5]];",    // non-integer
      "exports.positions=[[0,0,\"a\"],[1,0,0],[0,1,0]];exports.cells=[[0,1,2]];",  // non-number
      "exports.positions=[[0,0,0],[1,0,0],[0,1,0]];exports.cells=[[0,0,0]];",      // degenerate
  };
  for (const char* js : bad) {
    EXPECT_THROW(sss::parseTeapotJs(js), std::runtime_error) << js;
  }
}

TEST(SceneProceduralTest, TeapotParserOrientsOutward) {
  // A tetrahedron written with inward-facing (clockwise) cells comes out facing outward.
  const std::string inward =
      "exports.positions=[[1,1,1],[1,-1,-1],[-1,1,-1],[-1,-1,1]];\n"
      "exports.cells=[[0,1,2],[0,3,1],[0,2,3],[1,3,2]];\n";
  const std::string outward =
      "exports.positions=[[1,1,1],[1,-1,-1],[-1,1,-1],[-1,-1,1]];\n"
      "exports.cells=[[0,2,1],[0,1,3],[0,3,2],[1,2,3]];\n";
  for (const std::string& js : {inward, outward}) {
    const sss::MeshData m = sss::parseTeapotJs(js);
    EXPECT_GT(signedVolume(m), 0.0);
    EXPECT_EQ(outwardFraction(m, glm::vec3(0.0f)), 1.0);
    EXPECT_EQ(windingAgreement(m), 1.0);
  }
}

// ---- Mesh helpers ---------------------------------------------------------------------------

TEST(SceneMeshTest, SmoothNormalsShareSeams) {
  // Two triangles folded along the shared edge x = 0, with the edge's vertices duplicated (as
  // at a UV seam): the duplicates must get one shared, averaged normal.
  sss::MeshData m;
  auto vtx = [](float x, float y, float z) {
    sss::Vertex v{};
    v.position = {x, y, z};
    return v;
  };
  // A valley: wings rise from the edge to z = 1 at x = -1 and x = +1; face normals (1,0,1) on
  // the left and (-1,0,1) on the right.
  m.vertices = {vtx(0, 0, 0), vtx(0, 1, 0), vtx(-1, 0, 1),  // left wing
                vtx(0, 0, 0), vtx(1, 0, 1), vtx(0, 1, 0)};  // right wing, edge duplicated
  m.indices = {0, 1, 2, 3, 4, 5};
  sss::computeSmoothNormals(m);
  EXPECT_EQ(m.vertices[0].normal, m.vertices[3].normal);
  EXPECT_EQ(m.vertices[1].normal, m.vertices[5].normal);
  EXPECT_NEAR(glm::length(m.vertices[0].normal), 1.0f, 1e-6f);
  EXPECT_NEAR(m.vertices[0].normal.x, 0.0f, 1e-6f);  // the two tilts cancel
  EXPECT_GT(m.vertices[0].normal.z, 0.0f);
  EXPECT_GT(m.vertices[2].normal.x, 0.5f);  // an unshared corner keeps its own face's tilt
}

TEST(SceneMeshTest, SmoothNormalsAreAreaWeighted) {
  // A big triangle facing +Z and a small one facing +X share vertex 0.
  sss::MeshData m;
  auto vtx = [](float x, float y, float z) {
    sss::Vertex v{};
    v.position = {x, y, z};
    return v;
  };
  m.vertices = {vtx(0, 0, 0), vtx(10, 0, 0), vtx(0, 10, 0), vtx(0, 1, 0), vtx(0, 0, -1)};
  m.indices = {0, 1, 2, 0, 4, 3};
  sss::computeSmoothNormals(m);
  const glm::vec3 n = m.vertices[0].normal;
  EXPECT_GT(n.z, 0.99f);  // area 50 vs 0.5: dominated by the big face
  EXPECT_GT(n.x, 0.0f);
}

TEST(SceneMeshTest, TangentsSurviveDegenerateUvs) {
  // All UVs equal: no tangent information at all; frames must still be orthonormal.
  sss::MeshData m = sss::makeUvSphere(8, 4);
  for (sss::Vertex& v : m.vertices) v.uv = glm::vec2(0.5f);
  sss::computeTangents(m);
  expectOrthonormalFrames(m);
  // Mirrored UVs flip the handedness.
  sss::MeshData q = sss::makeUvSphere(8, 4);
  for (sss::Vertex& v : q.vertices) v.uv.x = 1.0f - v.uv.x;
  sss::MeshData r = sss::makeUvSphere(8, 4);
  sss::computeTangents(q);
  for (size_t i = 0; i < q.vertices.size(); ++i) {
    EXPECT_EQ(q.vertices[i].tangent.w, -r.vertices[i].tangent.w) << i;
  }
}

TEST(SceneMeshTest, BoundsOfEmptyMesh) {
  sss::MeshData m;
  m.boundsMin = glm::vec3(5.0f);
  sss::computeBounds(m);
  EXPECT_EQ(m.boundsMin, glm::vec3(0.0f));
  EXPECT_EQ(m.boundsMax, glm::vec3(0.0f));
}

}  // namespace
