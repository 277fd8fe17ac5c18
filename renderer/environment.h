// HDR environments for image-based lighting, on the CPU: an equirectangular map made ready for
// the renderer once (docs/environment.md). Its sun, when it has one, is found and taken out as
// a directional light; what remains is prefiltered into diffuse irradiance (a small cube, the
// cosine convolution summed exactly: third-order spherical harmonics were 4-21 % off on the
// shared maps) and a GGX-prefiltered cube mip chain for specular (filtered importance
// sampling, as Filament's cmgen and the glTF Sample Viewer do), with the split-sum DFG table
// beside it. Pure functions and plain data: no device; the renderer uploads the result.
//
// Directions are world directions before environment.rotation: y up, the default camera on +z.
// A direction (x, y, z) is the map's column u = atan2(z, x) / 2pi + 0.5 and row
// v = 0.5 - asin(y) / pi (v = 0 the top row).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "params.h"

namespace sss {

// Linear radiance, 3 floats a pixel, row 0 the top (v = 0).
struct EnvironmentImage {
  uint32_t width = 0, height = 0;
  std::vector<float> rgb;
  glm::vec3 at(uint32_t x, uint32_t y) const {
    const float* p = &rgb[(size_t(y) * width + x) * 3];
    return {p[0], p[1], p[2]};
  }
};

// The direction of the map's pixel centre (x + 0.5, y + 0.5), and the solid angle it covers.
glm::vec3 equirectDirection(float u, float v);
glm::vec2 equirectUv(glm::vec3 direction);
double equirectPixelSolidAngle(uint32_t y, uint32_t width, uint32_t height);

// A map's sun as a directional light: towards the sun, its linear colour (luminance 1), its
// power (the irradiance it gives a surface facing it: luminance, the map's units times
// steradians) and its apparent angular radius.
struct EnvironmentSun {
  glm::vec3 direction{0.0f, 1.0f, 0.0f};
  glm::vec3 color{1.0f};
  float power = 0.0f;
  float angularRadius = 0.0f;  // radians
};

// One map prefiltered for the renderer (with its sun taken out, or left in).
struct PrefilteredEnvironment {
  // Diffuse: irradiance over pi, E(n) / pi, in a cube of irradianceSize texels a face (RGB
  // floats, the faces as the specular levels'): a white Lambertian surface under it has that
  // radiance (1 in a uniform environment of radiance 1).
  uint32_t irradianceSize = 0;
  std::vector<float> irradiance;
  // Specular: a cube per roughness level, level i for roughness i / (levels - 1), face order
  // +x -x +y -y +z -z (Vulkan's), each face size(i) x size(i) RGB floats, row 0 the top.
  uint32_t cubeSize = 0;  // level 0's face size
  std::vector<std::vector<float>> cubeLevels;
  uint32_t levelSize(size_t level) const { return std::max(1u, cubeSize >> level); }
};

// A map of the library, ready for the renderer: what it shows behind the model, its sun, and
// both prefilterings (the sun taken out for environment.sun "auto", left in for "off"; the same
// when the map has no sun).
struct Environment {
  EnvironmentImage background;  // the map (at most 2048 wide) for the sharp background
  std::optional<EnvironmentSun> sun;
  PrefilteredEnvironment withoutSun;  // sun "auto"
  PrefilteredEnvironment withSun;     // sun "off"
  double prefilterSeconds = 0.0;      // the time makeEnvironment took
  // The radiant power (luminance times steradians) of the map, and of what withoutSun plus the
  // sun light hold: equal within a percent (the sun's extraction conserves power).
  double mapPower = 0.0, extractedPower = 0.0;

  const PrefilteredEnvironment& prefiltered(SunMode mode) const { return mode == SunMode::Off ? withSun : withoutSun; }
};

// Finds the map's sun: its brightest compact region, taken when it is bright against the rest
// and small (docs/environment.md gives the thresholds); nullopt for a map without one. With
// `removed`, the sun's pixels there are replaced by their surroundings.
std::optional<EnvironmentSun> extractSun(const EnvironmentImage& map, EnvironmentImage* removed = nullptr);

// The irradiance cube of a map (E(n) / pi at each texel's direction), `size` texels a face.
void prefilterIrradiance(const EnvironmentImage& map, uint32_t size, PrefilteredEnvironment& out);
// One cube level (`size` texels a face, RGB floats, the faces as above) at direction n:
// bilinear, across the faces' edges as a seamless cube sampler filters.
glm::vec3 sampleCubeLevel(std::span<const float> faces, uint32_t size, glm::vec3 n);
// E(n) / pi from the cube, bilinear within the face that holds n (as a sampler would).
glm::vec3 sampleIrradiance(const PrefilteredEnvironment& env, glm::vec3 n);
// E(n) / pi at a normal map's normal n on skin whose geometric normal is g (both of unit
// length), as the G-buffer gives it: the cube at g, read per vertex, scaled by its luminance's
// slope over the tilt n - g, found by forward differences a quarter radian along two directions
// across g (gbuffer_vertex.glsl).
glm::vec3 irradianceAtMappedNormal(const PrefilteredEnvironment& env, glm::vec3 g, glm::vec3 n);
// The specular cube at one level of detail: what a trilinear read of the chain at `lod` gives
// at the texel centres of level floor(lod), whose face size it sets in `size`; the level itself
// at a whole lod or past the last. Where every pixel of a draw has the same roughness (the
// skin's, a session parameter), the G-buffer reads it with one bilinear lookup instead of
// filtering two levels per pixel (lavapipe filters in software: about 5 % of the G-buffer).
std::vector<float> specularAtLod(const PrefilteredEnvironment& env, float lod, uint32_t& size);
// The direction of a cube texel's centre, (s, t) in [-1, 1], t downwards (the Vulkan / OpenGL
// cube map convention), and the inverse: the face and (s, t) of a direction.
glm::vec3 cubeDirection(uint32_t face, float s, float t);
uint32_t cubeFaceOf(glm::vec3 d, float& s, float& t);

// The GGX-prefiltered cube mip chain of a map.
void prefilterSpecular(const EnvironmentImage& map, uint32_t cubeSize, uint32_t levels, PrefilteredEnvironment& out);

// The whole preparation of a map: sun, both prefilterings, the background. Throws
// std::invalid_argument for an empty map.
std::shared_ptr<const Environment> makeEnvironment(EnvironmentImage map);

// The split-sum DFG table (Karis 2013): for n.v (x) and roughness (y) over [0, 1], the scale
// (A) and bias (B) of F0 in the GGX specular's directional albedo, RG per texel, size x size.
std::vector<float> dfgTable(uint32_t size);

}  // namespace sss
