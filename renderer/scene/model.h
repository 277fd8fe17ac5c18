// A model as the renderer will take it: every triangle primitive of a glTF 2.0 file in model
// space (node transforms applied), its metallic-roughness materials and decoded textures, and
// what the library reports about it (bounds, triangles, a suggested scale). Built only by
// importModel (model_import.h) from untrusted bytes, so everything in it has been checked:
// indices are in range, positions finite and bounded, images within the limits.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "params.h"
#include "scene/mesh.h"

namespace sss {

// glTF sampler wrap modes (the numeric values are glTF's).
enum class TextureWrap : uint32_t { Repeat = 10497, ClampToEdge = 33071, MirroredRepeat = 33648 };

// One texture slot of a material: the image (an index into ModelData::images) and how it is
// sampled. Only TEXCOORD_0 is read; a slot naming another set is dropped with a warning.
struct TextureRef {
  uint32_t image = 0;
  TextureWrap wrapS = TextureWrap::Repeat;
  TextureWrap wrapT = TextureWrap::Repeat;
  bool operator==(const TextureRef&) const = default;
};

// glTF alphaMode. BLEND is drawn as MASK with the material's cutoff (docs/models.md): the
// deferred pipeline has no sorted transparent pass, and hair cards and lashes, the BLEND
// materials of head scans, look right cut out.
enum class AlphaMode { Opaque, Mask, Blend };

struct ModelMaterial {
  std::string name;  // the glTF name; "material N" when it has none, "default" for glTF's default
  glm::vec4 baseColorFactor{1.0f};
  std::optional<TextureRef> baseColorTexture;  // sRGB
  float metallicFactor = 1.0f;
  float roughnessFactor = 1.0f;
  std::optional<TextureRef> metallicRoughnessTexture;  // linear: G roughness, B metallic
  std::optional<TextureRef> normalTexture;             // linear, tangent space
  float normalScale = 1.0f;
  std::optional<TextureRef> occlusionTexture;  // linear, R
  float occlusionStrength = 1.0f;
  // A specular-intensity map in R (linear): the built-in head's Map-SPEC.jpg. Uploads leave it
  // empty (KHR_materials_specular is not read).
  std::optional<TextureRef> specularTexture;
  AlphaMode alphaMode = AlphaMode::Opaque;
  float alphaCutoff = 0.5f;  // MASK (and BLEND, drawn as MASK)
  bool doubleSided = false;
  // extras.skin of the file when it is a boolean; otherwise scene.skin_materials decides.
  std::optional<bool> skin;
  bool operator==(const ModelMaterial&) const = default;
};

// Decoded 8-bit RGBA (rows top to bottom, as glTF's UV origin expects).
struct ModelImage {
  std::string name;      // the glTF name, else "image N"
  std::string mimeType;  // "image/png" or "image/jpeg"
  ImageData pixels;
  bool colour = false;  // used as a base colour texture (sampled as sRGB)
  bool data = false;    // used as normal, occlusion or metallic-roughness data (linear)
  bool operator==(const ModelImage&) const = default;
};

struct ModelPrimitive {
  MeshData mesh;  // model space, tangents filled (from TANGENT or computed), bounds set
  uint32_t material = 0;  // index into ModelData::materials
  uint32_t meshIndex = 0;       // glTF mesh, primitive and node it came from (for messages)
  uint32_t primitiveIndex = 0;
  uint32_t nodeIndex = 0;
  bool hasTexcoords = false;  // TEXCOORD_0 present (else every uv is 0: untextured)
  bool normalsComputed = false;   // NORMAL was missing (or unusable) and was computed
  bool tangentsFromFile = false;  // TANGENT was read, not computed
};

struct ModelData {
  std::vector<ModelPrimitive> primitives;
  std::vector<ModelMaterial> materials;
  std::vector<ModelImage> images;
  // Model space to world space before scene.model_scale: identity for uploads (glTF is in
  // metres); the built-in head's placement (5 cm per mesh unit, its centre at the origin).
  glm::mat4 placement{1.0f};
  glm::vec3 boundsMin{0.0f}, boundsMax{0.0f};  // model space, over every primitive
  uint32_t meshCount = 0;  // distinct glTF meshes drawn (instances count once)
  uint64_t triangleCount = 0;
  uint64_t vertexCount = 0;
  std::vector<std::string> extensionsUsed;
  // What was read but ignored (TEXCOORD_1 slots, unknown optional extensions, ...).
  std::vector<std::string> warnings;

  // Bounds in metres in world space (placement applied), before scene.model_scale.
  glm::vec3 worldBoundsMin() const;
  glm::vec3 worldBoundsMax() const;
  // scene.model_scale that brings the largest world extent to head size (about 25 cm): 1 when
  // it is already between 5 cm and 2.5 m, else the nearest power of ten (0.01 for a head
  // authored in centimetres, 0.001 in millimetres).
  double suggestedScale() const;
  uint64_t textureCount() const { return images.size(); }
  // Bytes the CPU copy holds (vertices, indices, decoded pixels).
  uint64_t cpuBytes() const;
};

// The camera distance that frames a model of this bounding radius (metres, scale applied) as
// the default camera frames the built-in head (`headRadius`), at a vertical fov in degrees,
// clamped to the schema's camera.distance range (docs/models.md, Scale and framing).
double framingDistance(double radius, double headRadius, double fovyDegrees);
// Half the diagonal of the world bounds (placement applied, scale 1): the radius above; the
// box overload for GET /api/models' summaries (bounds in metres, as doubles).
double boundingRadius(const ModelData& model);
double boundingRadius(const std::array<double, 3>& boundsMin, const std::array<double, 3>& boundsMax);

// The framing of a model change (docs/models.md "Scale and framing"), the one rule sssd and
// sss-render apply: the model's suggested scale unless the request set the scale, and, unless
// it set the camera, the camera at the origin at framingDistance. Radii at scale 1.
void frameModel(RenderParams& params, double modelRadius, double suggestedScale, double headRadius, bool setsScale,
                bool setsCamera);

// The skin rule (docs/models.md): a material is skin when its extras.skin is true; when the file
// says false it is not; otherwise when scene.skin_materials names it or is ["*"].
bool isSkinMaterial(const ModelMaterial& material, const std::vector<std::string>& skinMaterials);

}  // namespace sss
