// From render parameters to GPU data (see view_setup.h).
#include "view_setup.h"

#include <algorithm>
#include <array>
#include <cmath>

#define GLM_FORCE_DEPTH_ZERO_TO_ONE
#include <glm/gtc/matrix_transform.hpp>

#include "color_temperature.h"

namespace sss {

const glm::vec3 kSphereColor{0.60f, 0.62f, 0.65f};
const glm::vec3 kTeapotColor{0.75f, 0.55f, 0.30f};
const glm::vec3 kBackgroundColor{0.018f, 0.020f, 0.024f};

namespace {

glm::vec3 toVec3(const std::array<double, 3>& a) { return {float(a[0]), float(a[1]), float(a[2])}; }

glm::vec3 srgbToLinear(glm::vec3 c) {
  auto f = [](float v) { return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f); };
  return {f(c.r), f(c.g), f(c.b)};
}

}  // namespace

glm::vec3 cameraPosition(const CameraParams& c) {
  float yaw = glm::radians(float(c.yaw)), pitch = glm::radians(float(c.pitch));
  glm::vec3 dir{std::cos(pitch) * std::sin(yaw), std::sin(pitch), std::cos(pitch) * std::cos(yaw)};
  return toVec3(c.target) + float(c.distance) * dir;
}

glm::vec3 lightPosition(const LightParams& light, double time) {
  glm::vec3 p = toVec3(light.position);
  if (!light.animate) return p;
  double turns = std::fmod(time / kLightOrbitSeconds, 1.0);
  float angle = float(turns * 2.0 * M_PI);
  float c = std::cos(angle), s = std::sin(angle);
  return {c * p.x + s * p.z, p.y, -s * p.x + c * p.z};
}

glm::vec3 fitzpatrickTint(int type) {
  // Representative skin colours of Fitzpatrick types I-VI (sRGB), after common dermatology
  // charts; the tint is each one's linear ratio to type II, which the scan's albedo resembles.
  static const glm::vec3 kSkin[6] = {{0.949f, 0.800f, 0.700f}, {0.890f, 0.690f, 0.560f},
                                     {0.780f, 0.540f, 0.400f}, {0.630f, 0.410f, 0.290f},
                                     {0.440f, 0.270f, 0.180f}, {0.260f, 0.160f, 0.110f}};
  int i = std::clamp(type, 1, 6) - 1;
  return srgbToLinear(kSkin[i]) / srgbToLinear(kSkin[1]);
}

ShadowProjection shadowProjection(glm::vec3 lightPos, float casterRadius) {
  float distance = std::max(glm::length(lightPos), casterRadius * 1.05f);
  float halfAngle = std::asin(std::min(casterRadius / distance, 0.99f));
  float nearPlane = std::max(distance - casterRadius, 0.01f);
  float farPlane = distance + casterRadius;
  glm::vec3 up = std::abs(lightPos.y) > 0.95f * distance ? glm::vec3(0, 0, 1) : glm::vec3(0, 1, 0);
  glm::mat4 view = glm::lookAt(lightPos, glm::vec3(0.0f), up);
  // Vulkan's clip depth is 0..1 (ZO): glm's default (OpenGL's -1..1) put the half of the range
  // nearest the light behind the near clip plane, clipping the lit side of casters for lights
  // more than about a metre away, and gbuffer.frag's linearShadowDepth assumes 0..1.
  glm::mat4 proj = glm::perspectiveRH_ZO(2.0f * halfAngle, 1.0f, nearPlane, farPlane);
  return {proj * view, nearPlane, farPlane};
}

std::vector<PointLight> rigLights(const RenderParams& p) {
  std::vector<PointLight> lights;
  PointLight key = p.light;
  glm::vec3 keyPos = lightPosition(p.light, p.time);
  key.position = {keyPos.x, keyPos.y, keyPos.z};
  lights.push_back(key);
  for (const PointLight& extra : p.lights) lights.push_back(extra);
  if (lights.size() > size_t(gpu::kRigLights)) lights.resize(gpu::kRigLights);
  return lights;
}

float environmentRotation(const EnvironmentParams& environment) {
  return float(glm::radians(std::fmod(environment.rotation, 360.0)));
}

glm::vec3 environmentToWorld(glm::vec3 d, float rotation) {
  // About +y by +rotation (right-handed: counter-clockwise seen from above).
  const float c = std::cos(rotation), s = std::sin(rotation);
  return {c * d.x + s * d.z, d.y, -s * d.x + c * d.z};
}

namespace {

// The environment's part of the uniforms, and its sun as light slot gpu::kSunLight.
void setEnvironment(gpu::FrameUniforms& u, const RenderParams& p, const Environment& env, float casterRadius) {
  const EnvironmentParams& e = p.environment;
  const float rotation = environmentRotation(e);
  const float lastLevel = float(env.withoutSun.cubeLevels.size() - 1);
  // World to map: the inverse of environmentToWorld, about +y by -rotation.
  u.envRotation = glm::vec4(std::cos(rotation), std::sin(rotation), lastLevel, float(e.intensity));
  const float background = e.background == EnvironmentBackground::Environment ? 1.0f
                           : e.background == EnvironmentBackground::Blurred   ? 2.0f
                                                                              : 0.0f;
  u.envSettings = glm::vec4(1.0f, e.occlusion ? 1.0f : 0.0f, background, float(e.blur) * lastLevel);
  if (e.sun != SunMode::Auto || !env.sun) return;
  const EnvironmentSun& sun = *env.sun;
  const glm::vec3 pos = environmentToWorld(sun.direction, rotation) * kSunDistance;
  const ShadowProjection shadow = shadowProjection(pos, casterRadius);
  gpu::LightUniforms& light = u.lights[gpu::kSunLight];
  // Its irradiance over pi (the rig's convention for diffuse: albedo * colour * n.l), and pi
  // for its specular, which a physical irradiance scales (as the environment's own does).
  light.position = glm::vec4(pos, float(M_PI));
  // The penumbra of a disc of this angular radius at a few centimetres from its occluder, in
  // the map's texels (the filter reaches one texel at the rig's size).
  const float texelMetres = 2.0f * casterRadius / float(p.shadows.mapSize);
  const float penumbra = 2.0f * 0.03f * std::tan(sun.angularRadius);
  light.color = glm::vec4(sun.color * (sun.power * float(e.intensity) / float(M_PI)),
                          std::max(1.0f, penumbra / (2.0f * texelMetres)));
  light.shadowViewProj = shadow.viewProj;
  light.shadow = glm::vec4(shadow.nearPlane, shadow.farPlane, 1.0f / float(p.shadows.mapSize), kShadowNormalOffset);
}

}  // namespace

float transmittanceMmPerMetre(const SssParams& sss) {
  double width = std::max(sss.width, 1e-4);
  return float((3.0 / width) * (1.0 - sss.translucency) / (1.0 - kReferenceTranslucency));
}

float followSurfaceRejectPerMetre(const SssParams& sss) {
  double reach = 2.0 * std::max(sss.width, 1e-4) / 3.0;
  return float(1.0 / (4.0 * reach));
}

gpu::FrameUniforms makeFrameUniforms(const RenderParams& p, float aspect, glm::vec2 jitterNdc, float casterRadius,
                                     const Environment* environment) {
  gpu::FrameUniforms u{};
  glm::vec3 eye = cameraPosition(p.camera);
  u.view = glm::lookAt(eye, toVec3(p.camera.target), glm::vec3(0, 1, 0));
  u.proj = glm::perspectiveRH_ZO(glm::radians(float(p.camera.fovy)), aspect, kNearPlane, kFarPlane);
  u.proj[1][1] *= -1.0f;  // Vulkan's framebuffer y points down
  // clip.xy += jitter * clip.w, and clip.w = -z_view: an image-space shift at every depth.
  u.proj[2][0] -= jitterNdc.x;
  u.proj[2][1] -= jitterNdc.y;
  // In double: a direction rebuilt from a clip position near the far plane keeps its bits.
  u.invViewProj = glm::mat4(glm::inverse(glm::dmat4(u.proj) * glm::dmat4(u.view)));
  u.cameraPos = glm::vec4(eye, 1.0f);
  auto lights = rigLights(p);
  for (size_t i = 0; i < lights.size(); ++i) {
    glm::vec3 pos = toVec3(lights[i].position);
    ShadowProjection shadow = shadowProjection(pos, casterRadius);
    u.lights[i].position = glm::vec4(pos, 1.0f);
    u.lights[i].color = glm::vec4(colorTemperatureToLinearRgb(lights[i].temperature) * float(lights[i].intensity),
                                  lights[i].shadow ? 1.0f : 0.0f);
    u.lights[i].shadowViewProj = shadow.viewProj;
    u.lights[i].shadow = glm::vec4(shadow.nearPlane, shadow.farPlane, 1.0f / float(p.shadows.mapSize), kShadowNormalOffset);
  }
  u.ambient = glm::vec4(0.05f, 0.05f, 0.055f, 0.0f);
  float brdf = p.skin.brdf == Brdf::Kelemen ? 2.0f : p.skin.brdf == Brdf::Ggx ? 1.0f : 0.0f;
  u.skin = glm::vec4(float(p.skin.roughness), brdf, kSkinF0, float(p.skin.specular));
  u.skinTint = glm::vec4(fitzpatrickTint(p.skin.fitzpatrick), 0.0f);
  u.maps = glm::vec4(float(p.skin.normalStrength), p.skin.specularMap ? 1.0f : 0.0f, 1.0f, 0.0f);
  // Transmittance is subsurface light too: SSS off (or width 0) means opaque skin.
  bool transmit = p.sss.enabled && p.sss.transmittance && p.sss.width > 0.0;
  u.transmit = glm::vec4(transmit ? 1.0f : 0.0f, transmittanceMmPerMetre(p.sss), 0.0f, 0.0f);
  if (environment) setEnvironment(u, p, *environment, casterRadius);
  return u;
}

glm::vec2 sssUvPerMm(const RenderParams& p, float aspect) {
  float worldPerMm = float(p.sss.width) / 3.0f;
  float uvPerWorldAtUnitDepth = 0.5f / std::tan(glm::radians(float(p.camera.fovy)) * 0.5f);
  return {worldPerMm * uvPerWorldAtUnitDepth / aspect, worldPerMm * uvPerWorldAtUnitDepth};
}

namespace {

// Bounds of the part of a screen-space triangle inside [0, size] (Sutherland-Hodgman against
// the four edges); false when nothing is inside. A triangle crossing the screen's edge would
// otherwise count with its off-screen extent.
bool clippedBounds(std::array<glm::vec2, 3> triangle, glm::vec2 size, glm::vec2& lo, glm::vec2& hi) {
  // Most triangles lie wholly inside or wholly beyond one edge: what the clipping below would
  // give, without its allocations (the head's 17.7k triangles took over a millisecond per
  // rectangle that way, and a frame asks for several).
  const glm::vec2 tlo = glm::min(glm::min(triangle[0], triangle[1]), triangle[2]);
  const glm::vec2 thi = glm::max(glm::max(triangle[0], triangle[1]), triangle[2]);
  if (tlo.x >= 0.0f && tlo.y >= 0.0f && thi.x <= size.x && thi.y <= size.y) {
    lo = tlo;
    hi = thi;
    return true;
  }
  if (thi.x < 0.0f || thi.y < 0.0f || tlo.x > size.x || tlo.y > size.y) return false;
  std::vector<glm::vec2> poly(triangle.begin(), triangle.end()), next;
  for (int edge = 0; edge < 4 && !poly.empty(); ++edge) {
    const int axis = edge & 1;
    const bool upper = edge >= 2;
    const float bound = upper ? size[axis] : 0.0f;
    auto inside = [&](glm::vec2 v) { return upper ? v[axis] <= bound : v[axis] >= bound; };
    next.clear();
    for (size_t i = 0; i < poly.size(); ++i) {
      glm::vec2 cur = poly[i], prev = poly[(i + poly.size() - 1) % poly.size()];
      if (inside(cur) != inside(prev)) {
        float t = (bound - prev[axis]) / (cur[axis] - prev[axis]);
        next.push_back(prev + t * (cur - prev));
      }
      if (inside(cur)) next.push_back(cur);
    }
    poly.swap(next);
  }
  if (poly.empty()) return false;
  lo = hi = poly[0];
  for (glm::vec2 v : poly) {
    lo = glm::min(lo, v);
    hi = glm::max(hi, v);
  }
  return true;
}

}  // namespace

PixelRect grownRect(PixelRect r, int32_t by, uint32_t width, uint32_t height) {
  if (r.empty()) return r;
  const int64_t x0 = std::max<int64_t>(0, int64_t(r.x) - by), y0 = std::max<int64_t>(0, int64_t(r.y) - by);
  const int64_t x1 = std::min<int64_t>(width, int64_t(r.x) + r.width + by);
  const int64_t y1 = std::min<int64_t>(height, int64_t(r.y) + r.height + by);
  if (x1 <= x0 || y1 <= y0) return {};
  return {int32_t(x0), int32_t(y0), uint32_t(x1 - x0), uint32_t(y1 - y0)};
}

PixelRect unitedRect(PixelRect a, PixelRect b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  const int32_t x0 = std::min(a.x, b.x), y0 = std::min(a.y, b.y);
  const int32_t x1 = std::max(a.x + int32_t(a.width), b.x + int32_t(b.width));
  const int32_t y1 = std::max(a.y + int32_t(a.height), b.y + int32_t(b.height));
  return {x0, y0, uint32_t(x1 - x0), uint32_t(y1 - y0)};
}

PostRects postRects(PixelRect content, uint32_t width, uint32_t height, uint32_t bloomWidth, uint32_t bloomHeight,
                    bool bloom, float sigmaPixels) {
  if (!bloom || content.empty()) return {content, {}, {}};
  // Full-resolution pixels per bloom texel (4, or a little less where the size is not a
  // multiple of 4: the bloom target rounds up).
  const float sx = float(width) / float(bloomWidth), sy = float(height) / float(bloomHeight);
  // The bloom texels whose bright pass reads content (two texels of margin for its bilinear
  // taps and the rounding of the scale), grown by the blur's 3 sigma and its bilinear tap.
  const float sigmaLow = sigmaPixels * float(bloomHeight) / float(height);
  const int32_t reach = int32_t(std::ceil(3.0f * sigmaLow)) + 2;
  const int32_t bx0 = int32_t(std::floor(float(content.x) / sx)) - 2;
  const int32_t by0 = int32_t(std::floor(float(content.y) / sy)) - 2;
  const int32_t bx1 = int32_t(std::ceil(float(content.x + int32_t(content.width)) / sx)) + 2;
  const int32_t by1 = int32_t(std::ceil(float(content.y + int32_t(content.height)) / sy)) + 2;
  const PixelRect bright = grownRect({bx0, by0, uint32_t(bx1 - bx0), uint32_t(by1 - by0)}, 0, bloomWidth, bloomHeight);
  const PixelRect low =
      grownRect({bx0, by0, uint32_t(bx1 - bx0), uint32_t(by1 - by0)}, reach, bloomWidth, bloomHeight);
  // A full-resolution pixel's bilinear bloom tap reads the two texels about its centre: every
  // pixel within one texel of `low` (rounded outwards) may read a texel that is not 0.
  const int32_t x0 = int32_t(std::floor(float(low.x - 1) * sx)), y0 = int32_t(std::floor(float(low.y - 1) * sy));
  const int32_t x1 = int32_t(std::ceil(float(low.x + int32_t(low.width) + 1) * sx));
  const int32_t y1 = int32_t(std::ceil(float(low.y + int32_t(low.height) + 1) * sy));
  const PixelRect full = grownRect({x0, y0, uint32_t(x1 - x0), uint32_t(y1 - y0)}, 0, width, height);
  return {unitedRect(full, content), low, bright};
}

PixelRect sssPixelRect(const RenderParams& p, uint32_t width, uint32_t height, std::span<const glm::vec3> positions,
                       std::span<const uint32_t> triangles, float passReachMm, glm::vec2* reachPixels) {
  const PixelRect full{0, 0, width, height};
  if (reachPixels) *reachPixels = glm::vec2(float(width), float(height));  // (full: reach everything)
  const float aspect = float(width) / float(height);
  const gpu::FrameUniforms u = makeFrameUniforms(p, aspect);
  const glm::mat4 viewProj = u.proj * u.view;
  const glm::vec2 size{float(width), float(height)};
  struct Projected {
    glm::vec2 px;
    float depth;
  };
  std::vector<Projected> projected(positions.size());
  for (size_t i = 0; i < positions.size(); ++i) {
    glm::vec4 clip = viewProj * glm::vec4(positions[i], 1.0f);
    // clip.w is the linear view depth; the pixel is meaningless at or behind the camera.
    projected[i] = {clip.w > 0.0f ? (glm::vec2(clip) / clip.w * 0.5f + 0.5f) * size : glm::vec2(0.0f), clip.w};
  }
  glm::vec2 lo(1e30f), hi(-1e30f);
  float nearest = 1e30f;
  for (size_t t = 0; t + 2 < triangles.size(); t += 3) {
    const Projected& a = projected[triangles[t]];
    const Projected& b = projected[triangles[t + 1]];
    const Projected& c = projected[triangles[t + 2]];
    // A triangle reaching the near plane projects unboundedly: cover everything.
    if (std::min({a.depth, b.depth, c.depth}) <= 2.0f * kNearPlane) return full;
    glm::vec2 tlo, thi;
    if (!clippedBounds({a.px, b.px, c.px}, size, tlo, thi)) continue;  // off screen
    lo = glm::min(lo, tlo);
    hi = glm::max(hi, thi);
    nearest = std::min({nearest, a.depth, b.depth, c.depth});
  }
  if (nearest == 1e30f) return {};
  glm::vec2 reach = glm::vec2(passReachMm) * sssUvPerMm(p, aspect) / nearest * size + 2.0f;
  if (reachPixels) *reachPixels = reach;
  glm::vec2 p0 = glm::clamp(glm::floor(lo - reach), glm::vec2(0.0f), size);
  glm::vec2 p1 = glm::clamp(glm::ceil(hi + reach), glm::vec2(0.0f), size);
  if (p1.x <= p0.x || p1.y <= p0.y) return {};
  return {int32_t(p0.x), int32_t(p0.y), uint32_t(p1.x - p0.x), uint32_t(p1.y - p0.y)};
}

glm::mat4 headModelMatrix(glm::vec3 bmin, glm::vec3 bmax) {
  glm::vec3 centre = 0.5f * (bmin + bmax);
  centre.y = bmax.y - kHeadCentreBelowCrown;
  return glm::scale(glm::mat4(1.0f), glm::vec3(kHeadScale)) * glm::translate(glm::mat4(1.0f), -centre);
}

glm::mat4 sphereModelMatrix() {
  return glm::scale(glm::translate(glm::mat4(1.0f), {-0.155f, -0.02f, 0.05f}), glm::vec3(0.045f));
}

glm::mat4 teapotModelMatrix() {
  glm::mat4 m = glm::translate(glm::mat4(1.0f), {0.165f, -0.03f, 0.04f});
  m = glm::rotate(m, glm::radians(-30.0f), {0.0f, 1.0f, 0.0f});
  return glm::scale(m, glm::vec3(0.055f));
}

// Beside a model as beside the head (kHeadHalfWidth: the head's matrices above): the sphere
// 6.5 cm left of its side, the teapot 7.5 cm right of it.
glm::mat4 sphereModelMatrix(float halfWidth) {
  return glm::scale(glm::translate(glm::mat4(1.0f), {-(halfWidth + 0.065f), -0.02f, 0.05f}), glm::vec3(0.045f));
}

glm::mat4 teapotModelMatrix(float halfWidth) {
  glm::mat4 m = glm::translate(glm::mat4(1.0f), {halfWidth + 0.075f, -0.03f, 0.04f});
  m = glm::rotate(m, glm::radians(-30.0f), {0.0f, 1.0f, 0.0f});
  return glm::scale(m, glm::vec3(0.055f));
}

}  // namespace sss
