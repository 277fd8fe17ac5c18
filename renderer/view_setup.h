// From render parameters to what the GPU reads: camera and light placement, Fitzpatrick tints,
// the SSS step size and the object layout. Pure functions, unit-tested without a device.
//
// World scale: 1 unit = 1 metre. The scan is a bust 8.6 x 7.9 mesh units (shoulder to
// shoulder, chest to crown); scaled by kHeadScale the head is about 24 cm chin to crown and
// 18 cm ear to ear, and the origin is the centre of the head, which faces +Z. SSS width `w` (metres): one
// millimetre of d'Eon's diffusion profile spans w / 3 on the skin (the seed's step w * s / 3,
// with Unreal's NDC-to-UV factor 0.5 and the aspect ratio applied so that horizontal and
// vertical blurs cover the same distance). The separable kernel reaches +-2 profile mm, i.e.
// +-2w/3 (1 cm at the default w = 0.015); w = 0.003 is physical scale.
#pragma once

#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "environment.h"
#include "gpu_types.h"
#include "params.h"

namespace sss {

constexpr float kHeadScale = 0.05f;  // metres per mesh unit
// The head's centre lies this far below the crown (top of the mesh bounds), in mesh units.
constexpr float kHeadCentreBelowCrown = 2.45f;
constexpr float kNearPlane = 0.01f;
constexpr float kFarPlane = 20.0f;
constexpr float kSkinF0 = 0.028f;
constexpr float kLightOrbitSeconds = 8.0f;  // one turn of the animated light
// Bounding sphere (about the origin) of everything that casts shadows: the bust, sphere, teapot.
constexpr float kShadowCasterRadius = 0.34f;
constexpr float kShadowNormalOffset = 0.0015f;  // metres along the normal against acne
// Jimenez's reference translucency, at which thickness maps 1:1 onto profile millimetres.
constexpr double kReferenceTranslucency = 0.83;

glm::vec3 cameraPosition(const CameraParams& camera);
// Light position at `time` (rotated about +Y through the origin when animating).
glm::vec3 lightPosition(const LightParams& light, double time);
// Albedo multiplier of each Fitzpatrick type, relative to the scan (type II = identity).
glm::vec3 fitzpatrickTint(int type);

// A light's shadow-map projection: perspective from the light towards the origin, just wide and
// deep enough for the shadow casters' bounding sphere (`casterRadius` metres about the origin:
// kShadowCasterRadius for the head, more for a larger uploaded model).
struct ShadowProjection {
  glm::mat4 viewProj;
  float nearPlane;
  float farPlane;
};
ShadowProjection shadowProjection(glm::vec3 lightPosition, float casterRadius = kShadowCasterRadius);

// The lights of the rig in order (key, then `lights`), with their world positions at `time`:
// light slots 0..gpu::kRigLights - 1.
std::vector<PointLight> rigLights(const RenderParams& params);

// Everything but the asset-dependent specular-map scale (maps.z), which the renderer sets.
// `jitterNdc` shifts the image by that much in normalised device coordinates (a sub-pixel
// offset for the samples of a refined still). `environment`: the map that lights the frame with
// params.environment's settings (its sun, with sun "auto", in light slot gpu::kSunLight);
// null: none.
gpu::FrameUniforms makeFrameUniforms(const RenderParams& params, float aspect, glm::vec2 jitterNdc = glm::vec2(0.0f),
                                     float casterRadius = kShadowCasterRadius, const Environment* environment = nullptr);

// The environment's rotation about +y in radians, 360 degrees folded to 0 exactly (so that a
// turn by 360 renders as 0 does, bit for bit).
float environmentRotation(const EnvironmentParams& environment);
// A direction of the map turned into the world by the rotation (counter-clockwise seen from
// above for positive degrees), and back.
glm::vec3 environmentToWorld(glm::vec3 mapDirection, float rotation);
// Where a sun light sits: far enough that its rays are parallel over the model.
constexpr float kSunDistance = 50.0f;

// Profile millimetres per metre of thickness for transmittance (docs/pipeline.md, transmittance).
float transmittanceMmPerMetre(const SssParams& sss);
// Follow surface: a sample's weight falls to 0 over a depth difference of 4 kernel reaches.
float followSurfaceRejectPerMetre(const SssParams& sss);

// UV offset of one profile millimetre at linear depth 1, along x and y.
glm::vec2 sssUvPerMm(const RenderParams& params, float aspect);

// A rectangle of pixels, origin top-left. Empty when width or height is 0.
struct PixelRect {
  int32_t x = 0, y = 0;
  uint32_t width = 0, height = 0;
  bool empty() const { return width == 0 || height == 0; }
  bool contains(int32_t px, int32_t py) const {
    return px >= x && py >= y && px < x + int32_t(width) && py < y + int32_t(height);
  }
};

// The pixels the SSS passes must cover on a width x height target: the union of the skin
// mesh's triangles (world positions + triangle list) clipped to the screen, grown by the
// farthest a single blur pass reads (`passReachMm` profile millimetres at the nearest on-screen
// skin depth) plus two pixels for bilinear taps; clamped to the screen. Outside it no pixel is
// skin and no skin pixel reads, so the passes can skip it (on a CPU device a full-screen pass
// costs the same for every pixel, skin or not). The whole screen when a triangle reaches the
// near plane; empty when the skin is off screen. A few thousand triangles: ~0.1 ms.
// `reachPixels`, when given, receives the growth in pixels (x, y) of one pass's reach.
PixelRect sssPixelRect(const RenderParams& params, uint32_t width, uint32_t height,
                       std::span<const glm::vec3> skinPositions, std::span<const uint32_t> skinTriangles,
                       float passReachMm, glm::vec2* reachPixels = nullptr);

// `r` grown by `by` pixels each way, clamped to width x height (empty stays empty).
PixelRect grownRect(PixelRect r, int32_t by, uint32_t width, uint32_t height);
// The smallest rectangle holding both (an empty one adds nothing).
PixelRect unitedRect(PixelRect a, PixelRect b);

// Where bloom and the composite must run. Outside `content` (every pixel the G-buffer and SSS
// may have made other than the background) the G-buffer holds the background, whose bright
// pass gives 0 when its luminance is under the threshold, so the bloom there is 0 and the
// composite the background's one colour: the passes clear those pixels and shade only these
// rectangles (a CPU device pays a full-screen pass per pixel; the head covers ~40 % of a 720p
// frame). `bloom`: the bloom's rectangle at its resolution, the content's texels grown by the
// blur's reach (3 sigma each way, `sigmaPixels` in full-resolution pixels, plus bilinear
// taps); `composite`: full resolution, the content and every pixel whose bilinear bloom tap
// reads into `bloom`. `bright`: the bloom's texels whose bright pass reads content (the rest
// of `bloom` only receives the blur). Without bloom, `composite` is the content.
struct PostRects {
  PixelRect composite;
  PixelRect bloom;
  PixelRect bright;
};
PostRects postRects(PixelRect content, uint32_t width, uint32_t height, uint32_t bloomWidth, uint32_t bloomHeight,
                    bool bloom, float sigmaPixels);

// Model matrices of the scene objects (the head's centre at the origin, facing +Z).
glm::mat4 headModelMatrix(glm::vec3 meshBoundsMin, glm::vec3 meshBoundsMax);
glm::mat4 sphereModelMatrix();
glm::mat4 teapotModelMatrix();
// Beside a model `halfWidth` metres wide either side of the origin (an uploaded model; the
// head's own placement above is these at kHeadHalfWidth, up to float rounding).
constexpr float kHeadHalfWidth = 0.09f;
glm::mat4 sphereModelMatrix(float halfWidth);
glm::mat4 teapotModelMatrix(float halfWidth);
extern const glm::vec3 kSphereColor;
extern const glm::vec3 kTeapotColor;
extern const glm::vec3 kBackgroundColor;  // linear

}  // namespace sss
