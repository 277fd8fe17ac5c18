// A glTF model of the library (scene/model.h's ModelData) on the device: one vertex and index
// buffer per primitive, each image uploaded in the encoding its materials sample it in (sRGB
// for base colour, linear for normal maps), and the per-frame draw constants of its materials.
//
// Placement: the centre of the model's world bounds goes to the origin, where the built-in head
// sits, and scene.model_scale scales it about that point; so the camera, the shadow frusta
// (kShadowCasterRadius), the sphere and the teapot frame a head-sized model as they frame the
// head (docs/models.md, "Scale and framing").
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "passes/pass_common.h"
#include "scene/model.h"
#include "vk/resources.h"

namespace sss {

struct GpuModel {
  // Unique per upload for the life of the Renderer: what the targets' reuse keys hold (an
  // address could be reused by a later model).
  uint64_t serial = 0;
  struct Primitive {
    GpuMesh mesh;
    uint32_t material = 0;
    glm::vec3 boundsMin{0.0f}, boundsMax{0.0f};  // model space
    bool fileTangents = false;  // the file's TANGENT: the normal map uses them (else per pixel)
  };
  std::vector<Primitive> primitives;
  std::vector<ModelMaterial> materials;
  std::vector<std::optional<vkx::Image>> colourImages;  // by ModelData image index (sRGB)
  std::vector<std::optional<vkx::Image>> dataImages;    // (UNORM)
  glm::mat4 placement{1.0f};  // model space to world, centred at the origin (scale 1)
  float radius = 0.0f;        // of the bounding sphere about the origin, metres at scale 1
  float halfWidth = 0.0f;     // half the world bounds' extent along x, metres at scale 1
  uint64_t deviceBytes = 0;

  // Model space to world space at scene.model_scale `scale`.
  glm::mat4 modelMatrix(double scale) const;
  // The upload of a material's texture slot in the encoding asked for; null when the slot is
  // empty (or, which the import rules out, names an image uploaded only the other way).
  const vkx::Image* image(const std::optional<TextureRef>& slot, bool srgb) const {
    if (!slot) return nullptr;
    const auto& images = srgb ? colourImages : dataImages;
    return slot->image < images.size() && images[slot->image] ? &*images[slot->image] : nullptr;
  }
};

GpuModel uploadModel(const vkx::Context& ctx, const vk::raii::CommandPool& pool, const ModelData& model,
                     uint64_t serial);

}  // namespace sss
