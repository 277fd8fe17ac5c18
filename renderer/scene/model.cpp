// ModelData's derived figures and the skin rule (model.h).
#include "scene/model.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "params.h"

namespace sss {
namespace {

// The eight corners of the model-space box through `placement`: the world box around them.
std::pair<glm::vec3, glm::vec3> worldBox(const ModelData& m) {
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(std::numeric_limits<float>::lowest());
  for (int i = 0; i < 8; ++i) {
    const glm::vec3 corner((i & 1) ? m.boundsMax.x : m.boundsMin.x, (i & 2) ? m.boundsMax.y : m.boundsMin.y,
                           (i & 4) ? m.boundsMax.z : m.boundsMin.z);
    const glm::vec3 w = glm::vec3(m.placement * glm::vec4(corner, 1.0f));
    lo = glm::min(lo, w);
    hi = glm::max(hi, w);
  }
  return {lo, hi};
}

}  // namespace

glm::vec3 ModelData::worldBoundsMin() const { return worldBox(*this).first; }
glm::vec3 ModelData::worldBoundsMax() const { return worldBox(*this).second; }

double ModelData::suggestedScale() const {
  const glm::vec3 extent = worldBoundsMax() - worldBoundsMin();
  const double largest = std::max({double(extent.x), double(extent.y), double(extent.z)});
  constexpr double kHeadSize = 0.25, kSmallest = 0.05, kLargest = 2.5;
  if (!(largest > 0.0) || (largest >= kSmallest && largest <= kLargest)) return 1.0;
  // Powers of ten undo a unit mistake exactly (centimetres: 0.01, millimetres: 0.001).
  const double scale = std::pow(10.0, std::round(std::log10(kHeadSize / largest)));
  return std::clamp(scale, 1e-4, 1e4);  // the range of scene.model_scale
}

uint64_t ModelData::cpuBytes() const {
  uint64_t bytes = 0;
  for (const ModelPrimitive& p : primitives)
    bytes += p.mesh.vertices.size() * sizeof(Vertex) + p.mesh.indices.size() * sizeof(uint32_t);
  for (const ModelImage& i : images) bytes += i.pixels.rgba.size();
  return bytes;
}

double framingDistance(double radius, double headRadius, double fovyDegrees) {
  const CameraParams defaults;
  const double fovRatio = std::tan(defaults.fovy * M_PI / 360.0) / std::tan(fovyDegrees * M_PI / 360.0);
  const double d = defaults.distance * (radius / std::max(headRadius, 1e-6)) * fovRatio;
  return std::clamp(d, 0.05, 5.0);  // the schema's camera.distance range
}

double boundingRadius(const std::array<double, 3>& lo, const std::array<double, 3>& hi) {
  double sum = 0.0;
  for (int i = 0; i < 3; ++i) sum += (hi[i] - lo[i]) * (hi[i] - lo[i]);
  return 0.5 * std::sqrt(sum);
}

double boundingRadius(const ModelData& model) {
  const glm::vec3 lo = model.worldBoundsMin(), hi = model.worldBoundsMax();
  return boundingRadius({lo.x, lo.y, lo.z}, {hi.x, hi.y, hi.z});
}

void frameModel(RenderParams& params, double modelRadius, double suggestedScale, double headRadius, bool setsScale,
                bool setsCamera) {
  if (!setsScale) params.scene.modelScale = std::clamp(suggestedScale, 0.0001, 10000.0);  // the schema's range
  if (setsCamera) return;
  params.camera.target = {0.0, 0.0, 0.0};
  params.camera.distance = framingDistance(modelRadius * params.scene.modelScale, headRadius, params.camera.fovy);
}

bool isSkinMaterial(const ModelMaterial& material, const std::vector<std::string>& skinMaterials) {
  if (material.skin) return *material.skin;
  return std::any_of(skinMaterials.begin(), skinMaterials.end(),
                     [&](const std::string& name) { return name == "*" || name == material.name; });
}

}  // namespace sss
