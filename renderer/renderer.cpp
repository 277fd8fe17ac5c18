// Renderer facade (see renderer.h): owns the Vulkan context, the shared scene (meshes,
// textures, samplers) and every pass; renders one frame into a client's RenderTarget:
//   shadow maps -> gbuffer -> SSS (separable or six-Gaussian) -> bloom -> composite -> FXAA or
//   accumulate / resolve -> readback,
// and for an A/B comparison side B's chain into a second set of images (sharing A's shadow maps
// and G-buffer where they would be equal), merged right of the split line before readback.
#include "renderer.h"

#include <time.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <unordered_map>
#include <utility>

#include "gpu_model.h"
#include "gpu_types.h"
#include "mipmaps.h"
#include "passes/accumulate_pass.h"
#include "passes/bloom_pass.h"
#include "passes/compare_pass.h"
#include "passes/composite_pass.h"
#include "passes/fxaa_pass.h"
#include "passes/gbuffer_pass.h"
#include "passes/readback_pass.h"
#include "passes/sss_separable_pass.h"
#include "passes/shadow_pass.h"
#include "passes/sss_reference_pass.h"
#include "passes/sss_six_gaussian_pass.h"
#include "render_target.h"
#include "scene/assets.h"
#include "scene/gltf_loader.h"
#include "scene/model.h"
#include "scene/procedural.h"
#include "sss_kernel.h"
#include "view_setup.h"
#include "vk/context.h"
#include "vk/resources.h"

// Under valgrind --tool=callgrind, the CPU profile (RendererConfig::profilePassCpu) also dumps
// the instruction counts of each pass: deterministic, whatever else loads the machine.
#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#define SSS_CALLGRIND_DUMP(name) CALLGRIND_DUMP_STATS_AT(name)
#define SSS_CALLGRIND_START() CALLGRIND_START_INSTRUMENTATION
#else
#define SSS_CALLGRIND_DUMP(name) (void)(name)
#define SSS_CALLGRIND_START() (void)0
#endif

namespace sss {
namespace {

double processCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

GpuMesh upload(const vkx::Context& ctx, const vk::raii::CommandPool& pool, const MeshData& mesh) {
  GpuMesh gpu;
  gpu.vertices = vkx::uploadBuffer(ctx, pool, std::as_bytes(std::span(mesh.vertices)),
                                   vk::BufferUsageFlagBits::eVertexBuffer);
  gpu.indices = vkx::uploadBuffer(ctx, pool, std::as_bytes(std::span(mesh.indices)),
                                  vk::BufferUsageFlagBits::eIndexBuffer);
  gpu.indexCount = static_cast<uint32_t>(mesh.indices.size());
  return gpu;
}

// Colour textures are sRGB (sampling returns linear values); data textures are UNORM.
vkx::Image uploadTexture(const vkx::Context& ctx, const vk::raii::CommandPool& pool, const ImageData& image,
                         bool srgb, const char* name) {
  auto chain = srgb ? buildSrgbMipChain(image) : buildLinearMipChain(image);
  std::vector<std::span<const uint8_t>> levels(chain.begin(), chain.end());
  return vkx::uploadTexture(ctx, pool, srgb ? vk::Format::eR8G8B8A8Srgb : vk::Format::eR8G8B8A8Unorm, image.width,
                            image.height, levels, name);
}

// 1 / the mean of the specular map's red channel, so that the map redistributes specular
// intensity over the face without changing its overall level.
float meanNormalisation(const ImageData& image) {
  double sum = 0.0;
  for (size_t i = 0; i < image.rgba.size(); i += 4) sum += image.rgba[i];
  double mean = sum / (255.0 * double(image.rgba.size() / 4));
  return mean > 1e-3 ? float(1.0 / mean) : 1.0f;
}

// `rgb` with the red channel of `alpha` as its alpha (both maps are data, mipmapped linearly).
ImageData withAlphaFrom(ImageData rgb, const ImageData& alpha) {
  if (rgb.width != alpha.width || rgb.height != alpha.height)
    throw AssetError("the specular map (" + std::to_string(alpha.width) + "x" + std::to_string(alpha.height) +
                     ") must match the normal map's size (" + std::to_string(rgb.width) + "x" +
                     std::to_string(rgb.height) + ")");
  for (size_t i = 0; i < rgb.rgba.size(); i += 4) rgb.rgba[i + 3] = alpha.rgba[i];
  return rgb;
}

// A 1x1 depth image cleared to the far plane, bound for lights that cast no shadow.
vkx::Image makeNoShadowMap(const vkx::Context& ctx, const vk::raii::CommandPool& pool) {
  using U = vk::ImageUsageFlagBits;
  vkx::Image img = vkx::createImage(ctx, {{1, 1}, fmt::kDepth, U::eDepthStencilAttachment | U::eSampled, 1,
                                          vk::ImageAspectFlagBits::eDepth, "no_shadow"});
  vkx::submitOnce(ctx, pool, [&](const vk::raii::CommandBuffer& cmd) {
    beginDepthRendering(cmd, img);
    cmd.endRendering();
    img.transition(cmd, vk::ImageLayout::eShaderReadOnlyOptimal);
  });
  return img;
}

vk::raii::Sampler makeCompareSampler(const vk::raii::Device& device) {
  // Nearest: lavapipe cannot filter D32 linearly; the shader filters gathered comparisons itself.
  return vk::raii::Sampler(device, vk::SamplerCreateInfo{.magFilter = vk::Filter::eNearest,
                                                         .minFilter = vk::Filter::eNearest,
                                                         .mipmapMode = vk::SamplerMipmapMode::eNearest,
                                                         .addressModeU = vk::SamplerAddressMode::eClampToEdge,
                                                         .addressModeV = vk::SamplerAddressMode::eClampToEdge,
                                                         .addressModeW = vk::SamplerAddressMode::eClampToEdge,
                                                         .compareEnable = VK_TRUE,
                                                         .compareOp = vk::CompareOp::eLessOrEqual,
                                                         .maxLod = 0.0f});
}

vk::raii::Sampler makeSampler(const vk::raii::Device& device, vk::Filter filter, vk::SamplerAddressMode mode,
                              bool mipmaps) {
  return vk::raii::Sampler(device, vk::SamplerCreateInfo{
                                       .magFilter = filter,
                                       .minFilter = filter,
                                       .mipmapMode = mipmaps ? vk::SamplerMipmapMode::eNearest : vk::SamplerMipmapMode::eNearest,
                                       .addressModeU = mode,
                                       .addressModeV = mode,
                                       .addressModeW = mode,
                                       .maxLod = mipmaps ? VK_LOD_CLAMP_NONE : 0.0f});
}

// Computes the separable kernel into the target's uniform buffer when the parameters it depends
// on changed since the last frame (a camera drag changes none of them).
void updateKernel(const vkx::Context& ctx, RenderTarget::Impl& t, const SssParams& s) {
  const auto& k = t.kernelParams;
  if (k && k->samples == s.samples && k->strength == s.strength && k->falloff == s.falloff) return;
  auto taps = computeSeparableKernel(s.samples, glm::vec3(s.strength[0], s.strength[1], s.strength[2]),
                                     glm::vec3(s.falloff[0], s.falloff[1], s.falloff[2]));
  gpu::SeparableKernel kernel{};
  for (size_t i = 0; i < taps.size() && i < size_t(gpu::kMaxKernelTaps); ++i)
    kernel.taps[i] = glm::vec4(taps[i].weight, taps[i].offset);
  std::memcpy(t.kernel.mapped, &kernel, sizeof(kernel));
  t.kernel.flush(ctx.device());
  t.kernelParams = s;
  t.kernelReachMm = 0.0f;
  for (const auto& tap : taps) t.kernelReachMm = std::max(t.kernelReachMm, std::abs(tap.offset));
}

std::vector<glm::vec3> worldPositions(const MeshData& mesh, const glm::mat4& model) {
  std::vector<glm::vec3> out;
  out.reserve(mesh.vertices.size());
  for (const Vertex& v : mesh.vertices) out.push_back(glm::vec3(model * glm::vec4(v.position, 1.0f)));
  return out;
}

// What an accumulation of samples shows: everything but how frames are streamed and the
// single-frame anti-aliasing (samples are accumulated before it).
// A comparison's sides accumulate separately (each its own target), so `compare` is not part
// of either's key: moving the split line keeps both accumulations.
RenderParams accumulationKeyOf(const RenderParams& p) {
  RenderParams key = p;
  key.stream = {};
  key.post.aa = PostParams{}.aa;
  key.compare = {};
  return key;
}

// The radical inverse of i in `base` (the Halton sequence): points in [0, 1) that cover it
// evenly for any count.
float halton(uint32_t i, uint32_t base) {
  float f = 1.0f, r = 0.0f;
  for (; i > 0; i /= base) {
    f /= float(base);
    r += f * float(i % base);
  }
  return r;
}

// Sub-pixel camera jitter of sample k in pixels: none for the first sample (a still's first
// frame is the image without refinement), then the Halton (2, 3) sequence, centred on the pixel.
glm::vec2 cameraJitterPx(uint32_t k) {
  if (k == 0) return glm::vec2(0.0f);
  return {halton(k, 2) - 0.5f, halton(k, 3) - 0.5f};
}

// Sub-pixel shift of the separable SSS taps of sample k (sss_separable.frag): 0.5 rounds each
// tap to its nearest pixel (the first sample); later samples draw it from [0, 1) along the
// Halton (5, 7) sequence, independent of the camera jitter's bases.
glm::vec2 sssTapShift(uint32_t k) {
  if (k == 0) return glm::vec2(0.5f);
  return {halton(k, 5), halton(k, 7)};
}

// Offset of sample k's shadow filter in shadow-map texels: none for the first sample, then the
// R2 sequence (Roberts' generalised golden ratio; independent of the Halton bases above) over
// [-1, 1]^2, so that the samples' 4x4-texel filters together average a 6x6 footprint and the
// map's texel grid no longer shows in the converged edge.
glm::vec2 shadowJitterTexels(uint32_t k) {
  if (k == 0) return glm::vec2(0.0f);
  const glm::vec2 r2 = glm::fract(glm::vec2(0.5f) + float(k) * glm::vec2(0.7548776662f, 0.5698402910f));
  return r2 * 2.0f - 1.0f;
}

// The parameters that the G-buffer and SSS depend on: all but post-processing, and the clock
// only while it moves the light.
RenderParams sceneKeyOf(const RenderParams& p) {
  RenderParams key = p;
  key.bloom = {};
  key.debug = {};
  key.post = {};
  key.stream = {};
  key.compare = {};
  if (!key.light.animate) key.time = 0.0;
  return key;
}

// The parameters the shadow maps and the G-buffer depend on beyond their uniforms: a
// comparison's side B can take side A's G-buffer when these and the uniforms are equal. SSS is
// left out because the G-buffer reads only its transmittance, which is in the uniforms.
RenderParams gbufferKeyOf(const RenderParams& p) {
  RenderParams key = sceneKeyOf(p);
  key.sss = {};
  return key;
}

// A reuse key names the model drawn by its upload serial, not by the session's spelling of
// scene.model (a name comes to mean a newer upload; the built-in head is drawn without one).
RenderParams withModel(RenderParams key, const GpuModel* model) {
  key.scene.model = model ? "#" + std::to_string(model->serial) : std::string(kDefaultModel);
  return key;
}

// The draw constants of a glTF material (gbuffer_shading.glsl): skin materials are shaded with
// the session's skin parameters (tint, roughness, specular model, transmittance) and get SSS;
// the others GGX with their own roughness and metallic.
gpu::ObjectConstants materialConstants(const ModelMaterial& m, bool skin, const glm::mat4& model) {
  gpu::ObjectConstants c{};
  c.model = model;
  c.color = m.baseColorFactor;
  c.material = glm::vec4(skin ? 1.0f : 0.0f, skin ? 1.0f : 0.0f, 0.0f, m.normalTexture ? 1.0f : 0.0f);
  const bool masked = m.alphaMode != AlphaMode::Opaque;
  // The maps' presence (GpuModel::image may still find no upload: then they stay off).
  c.textures = glm::vec4(m.occlusionTexture ? std::clamp(m.occlusionStrength, 0.0f, 1.0f) : 0.0f,
                         m.metallicRoughnessTexture && !skin ? 1.0f : 0.0f, 0.0f, 0.0f);
  c.surface = glm::vec4(m.normalScale, skin ? -1.0f : std::clamp(m.roughnessFactor, 0.02f, 1.0f),
                        masked ? std::max(m.alphaCutoff, 0.0f) : 0.0f,
                        skin ? 0.0f : std::clamp(m.metallicFactor, 0.0f, 1.0f));
  return c;
}

// A model's primitives (its skin ones only, with `skinOnly`) as world-space boxes, 12 triangles
// each however fine the mesh: a superset of their pixels for sssPixelRect.
struct ModelBoxes {
  std::vector<glm::vec3> corners;
  std::vector<uint32_t> triangles;
};
ModelBoxes modelBoxes(const GpuModel& model, const RenderParams& params, bool skinOnly) {
  static constexpr uint32_t kBoxTriangles[36] = {0, 1, 3, 0, 3, 2, 4, 6, 7, 4, 7, 5, 0, 4, 5, 0, 5, 1,
                                                 2, 3, 7, 2, 7, 6, 0, 2, 6, 0, 6, 4, 1, 5, 7, 1, 7, 3};
  ModelBoxes boxes;
  const glm::mat4 m = model.modelMatrix(params.scene.modelScale);
  for (const GpuModel::Primitive& prim : model.primitives) {
    if (skinOnly && !isSkinMaterial(model.materials[prim.material], params.scene.skinMaterials)) continue;
    const uint32_t base = uint32_t(boxes.corners.size());
    for (int c = 0; c < 8; ++c)
      boxes.corners.push_back(glm::vec3(m * glm::vec4((c & 1) ? prim.boundsMax.x : prim.boundsMin.x,
                                                      (c & 2) ? prim.boundsMax.y : prim.boundsMin.y,
                                                      (c & 4) ? prim.boundsMax.z : prim.boundsMin.z, 1.0f)));
    for (uint32_t i : kBoxTriangles) boxes.triangles.push_back(base + i);
  }
  return boxes;
}

using ShownColumns = RenderTarget::Impl::ShownColumns;

// FXAA's search reaches 1 + 1.5 + 2 + 4 + 12 pixels past its 3x3 neighbourhood: a side's
// composite covers its shown columns and this many more on each side.
constexpr int32_t kFxaaReachPx = 24;

// The columns a side's composite covers: its shown columns and what FXAA reads around them.
vk::Rect2D compositeArea(const ShownColumns& shown, vk::Extent2D extent) {
  const int32_t reach = shown.fxaa ? kFxaaReachPx : 0;
  const int32_t first = std::clamp(shown.first - reach, 0, int32_t(extent.width) - 1);
  const int32_t last = std::clamp(shown.last + reach, first + 1, int32_t(extent.width));
  return {{first, 0}, {uint32_t(last - first), extent.height}};
}

// `rect` within a side's shown columns (all of it without a restriction).
PixelRect shownPart(PixelRect rect, const std::optional<ShownColumns>& columns) {
  if (!columns) return rect;
  const int32_t first = std::max(rect.x, columns->first);
  const int32_t last = std::min(rect.x + int32_t(rect.width), columns->last);
  if (last <= first) return {};
  return {first, rect.y, uint32_t(last - first), rect.height};
}

// A comparison's side only needs its SSS where its composite reads it: bloom (13 taps over
// 3 sigma at quarter size, its bright pass and the composite's bilinear upsampling: 24 pixels
// more) reads the blurred diffuse that far beyond the composite's columns. The separable
// kernel's horizontal pass reads the G-buffer's diffuse, which is whole, so its output is exact
// in any columns; each step of the six-Gaussian cascade reads the previous step's output, so
// its columns grow by every step's reach (cascadeReachMm, in pixels at the nearest skin, two
// pixels a step for its bilinear taps, and 8 for its quarter-size steps' down- and
// upsampling). The frame is bit-identical in the shown columns (tests/render/compare_test.cpp).
// The reference kernel keeps the whole rect.
PixelRect restrictToShownColumns(PixelRect rect, const ShownColumns& shown, const RenderTarget::Impl& t,
                                 bool separable, float pxPerMm) {
  float margin = 2.0f;
  if (shown.fxaa) margin += float(kFxaaReachPx);
  if (shown.bloom) margin += 3.0f * float(shown.bloomRadius) * float(t.extent.height) / 720.0f + 24.0f;
  if (!separable)
    margin += SssSixGaussianPass::cascadeReachMm() * pxPerMm + 2.0f * float(sixGaussianProfile().size()) + 8.0f;
  const int32_t m = int32_t(std::ceil(margin));
  return shownPart(rect, ShownColumns{shown.first - m, shown.last + m});
}

// Two sides' G-buffer uniforms are equal but for their transmittance (transmit).
bool sameButTransmittance(gpu::FrameUniforms a, gpu::FrameUniforms b) {
  a.transmit = b.transmit = glm::vec4(0.0f);
  return std::memcmp(&a, &b, sizeof(a)) == 0;
}

}  // namespace

struct Renderer::Impl {
  // Member order is destruction order reversed: everything below `ctx` is destroyed first.
  vkx::Context ctx;
  vk::raii::CommandPool uploadPool;
  // Uploaded models on the device, by the address of their ModelData; an entry goes once every
  // owner of its ModelData has let go (checked at each render, when no frame is in flight).
  struct ModelEntry {
    std::weak_ptr<const ModelData> source;
    GpuModel gpu;
  };
  std::unordered_map<const ModelData*, ModelEntry> models;
  uint64_t nextModelSerial = 1;
  vk::raii::Sampler linearClamp;
  vk::raii::Sampler nearestClamp;
  vk::raii::Sampler textureSampler;
  vk::raii::Sampler shadowSampler;
  GpuMesh head, sphere, teapot;
  glm::mat4 headModel;
  // The head on the CPU (world positions, triangles): where SSS must run (sssPixelRect).
  std::vector<glm::vec3> headPositions;
  std::vector<uint32_t> headTriangles;
  // normalMap carries the specular map in its alpha: one texture fetch fewer per pixel.
  vkx::Image albedo, normalMap, white, flatNormal, noShadow;
  float specularMapScale;
  ShadowPass shadows;
  GBufferPass gbuffer;
  SssSeparablePass sssSeparable;
  SssSixGaussianPass sssSixGaussian;
  SssReferencePass sssReference;
  BloomPass bloom;
  CompositePass composite;
  AccumulatePass accumulation;
  FxaaPass fxaa;

  Impl(const RendererConfig& config, const MeshData& headMesh, const ImageData& albedoImage,
       const ImageData& normalImage, const ImageData& specularImage)
      : ctx({.device = config.device, .validation = config.validation,
             .printValidationMessages = config.printValidationMessages}),
        uploadPool(ctx.device(), vk::CommandPoolCreateInfo{.flags = vk::CommandPoolCreateFlagBits::eTransient,
                                                           .queueFamilyIndex = ctx.queueFamily()}),
        linearClamp(makeSampler(ctx.device(), vk::Filter::eLinear, vk::SamplerAddressMode::eClampToEdge, false)),
        nearestClamp(makeSampler(ctx.device(), vk::Filter::eNearest, vk::SamplerAddressMode::eClampToEdge, false)),
        textureSampler(makeSampler(ctx.device(), vk::Filter::eLinear, vk::SamplerAddressMode::eRepeat, true)),
        shadowSampler(makeCompareSampler(ctx.device())),
        head(upload(ctx, uploadPool, headMesh)),
        sphere(upload(ctx, uploadPool, makeUvSphere())),
        teapot(upload(ctx, uploadPool, makeTeapot())),
        headModel(headModelMatrix(headMesh.boundsMin, headMesh.boundsMax)),
        headPositions(worldPositions(headMesh, headModel)),
        headTriangles(headMesh.indices),
        albedo(uploadTexture(ctx, uploadPool, albedoImage, true, "albedo")),
        normalMap(uploadTexture(ctx, uploadPool, withAlphaFrom(normalImage, specularImage), false, "normal_specular_map")),
        white(uploadTexture(ctx, uploadPool, ImageData{1, 1, {255, 255, 255, 255}}, true, "white")),
        flatNormal(uploadTexture(ctx, uploadPool, ImageData{1, 1, {128, 128, 255, 255}}, false, "flat_normal")),
        noShadow(makeNoShadowMap(ctx, uploadPool)),
        specularMapScale(meanNormalisation(specularImage)),
        shadows(ctx),
        gbuffer(ctx),
        sssSeparable(ctx),
        sssSixGaussian(ctx),
        sssReference(ctx),
        bloom(ctx),
        composite(ctx),
        accumulation(ctx),
        fxaa(ctx) {
    // The default view's G-buffer pipelines (a still's and an interactive frame's), so that a
    // session's first frame does not wait for their compile. The default lights and BRDF do not
    // depend on the aspect or the jitter.
    const gpu::FrameUniforms defaults = makeFrameUniforms(RenderParams{}, 16.0f / 9.0f, glm::vec2(0.0f), 1.0f);
    for (bool interactive : {false, true})
      gbuffer.prepare(GBufferVariant::of(defaults, headConstants(), interactive, false));
  }

  // The built-in head's draw: skin, its specular map in the normal map's alpha.
  gpu::ObjectConstants headConstants() const {
    return {headModel, glm::vec4(1.0f), glm::vec4(1.0f), glm::vec4(1.0f, -1.0f, 0.0f, 0.0f)};
  }

  bool profilePassCpu = false;
  bool restrictPost = true;  // RendererConfig::postFullFrame off

  Samplers samplers() const { return {*linearClamp, *nearestClamp, *textureSampler, *shadowSampler}; }

  // Where single-frame anti-aliasing can change pixels: the head's (or an uploaded model's
  // primitive boxes') screen rectangle, or the whole frame when the sphere or the teapot (no
  // CPU copy of their meshes) is in the scene.
  PixelRect antiAliasingRect(const RenderParams& params, const RenderTarget::Impl& t, const GpuModel* model) const {
    if (params.scene.sphere || params.scene.teapot) return {0, 0, t.extent.width, t.extent.height};
    if (model) {
      const ModelBoxes all = modelBoxes(*model, params, false);
      return sssPixelRect(params, t.extent.width, t.extent.height, all.corners, all.triangles, 0.0f);
    }
    return sssPixelRect(params, t.extent.width, t.extent.height, headPositions, headTriangles, 0.0f);
  }

  // The GPU copy of `model` (made on first use), after dropping the copies nobody owns any
  // more; null for the built-in head.
  const GpuModel* gpuModel(const std::shared_ptr<const ModelData>& model) {
    for (auto it = models.begin(); it != models.end();)
      it = it->second.source.expired() ? models.erase(it) : std::next(it);
    if (!model) return nullptr;
    auto it = models.find(model.get());
    if (it == models.end())
      it = models.emplace(model.get(), ModelEntry{model, uploadModel(ctx, uploadPool, *model, nextModelSerial++)}).first;
    return &it->second.gpu;
  }

  // What one sample's images hold once its commands have completed (see commit).
  static constexpr uint32_t kInteractiveSample = ~0u;  // SampleKeys::sceneSample of interactive frames
  struct SampleKeys {
    RenderParams scene;
    uint32_t sceneSample = 0;
    std::array<std::optional<RenderTarget::Impl::ShadowKey>, gpu::kMaxLights> shadows;
    bool sceneReused = false;
    uint32_t shadowMapsRendered = 0;
    std::optional<ShownColumns> columns;  // a comparison's side: the columns its SSS covers
  };
  // The shadow maps a sample's G-buffer reads, and what each holds (a comparison's side B reads
  // side A's where its own would be equal).
  struct ShadowMaps {
    std::array<vkx::Image*, gpu::kMaxLights> maps{};
    std::array<std::optional<RenderTarget::Impl::ShadowKey>, gpu::kMaxLights> keys;
  };

  // Writes sample k's uniforms (returned) and SSS kernel into the target and says whether its
  // G-buffer and SSS result can be kept (keys.sceneReused). Clears the target's scene key: its
  // images are about to change.
  // `columns`: a comparison's side blurs only these (render() chooses them); nullopt: every column.
  SampleKeys beginSample(RenderTarget::Impl& t, const RenderParams& params, uint32_t k, bool interactive,
                         const GpuModel* model, gpu::FrameUniforms& uniforms,
                         std::optional<ShownColumns> columns = {});
  // Shadow maps (each skipped when its light and casters did not move, or taken from `shared`
  // when that holds an equal one) and the G-buffer. Not called when keys.sceneReused.
  ShadowMaps recordScene(FrameRecorder& rec, RenderTarget::Impl& t, const RenderParams& params,
                         const gpu::FrameUniforms& uniforms, SampleKeys& keys, bool interactive,
                         const GpuModel* model, const ShadowMaps* shared, vkx::Image* diffuseB = nullptr);
  // SSS: blurs diffuse in place, only within the rectangle around the skin. Not called when
  // keys.sceneReused.
  // `shown`: a comparison's side, whose frame shows only some columns of this target (nullopt:
  // all of them); the blur then covers only what those columns read.
  void recordSss(FrameRecorder& rec, RenderTarget::Impl& t, vkx::Image& geometryDepth, const RenderParams& params,
                 uint32_t k, const GpuModel* model, std::optional<ShownColumns> shown = {});
  // The rectangle recordSss blurs (empty: none).
  PixelRect sssRect(const RenderTarget::Impl& t, const RenderParams& params, const GpuModel* model,
                    std::optional<ShownColumns> shown) const;
  // Bloom and composite into target.output (and its ldr copy); `columns`: a comparison's side,
  // composited in its shown columns and what FXAA reads around them. Both shade only the
  // PostRects of the frame's content (`model`: null for the built-in head) unless restrictPost
  // is off. Returns the pixels the composite shaded.
  // `geometry`: antiAliasingRect(params, t, model), computed once per frame by the caller.
  uint64_t recordPost(FrameRecorder& rec, RenderTarget::Impl& t, const RenderParams& params, const GpuModel* model,
                      PixelRect geometry, const std::optional<ShownColumns>& columns = {});
  // The shadow maps the target holds from earlier frames, with what each holds: what a
  // comparison's side B may take when side A's scene is reused.
  ShadowMaps heldShadowMaps(RenderTarget::Impl& t) {
    ShadowMaps held;
    for (size_t i = 0; i < held.maps.size(); ++i) {
      held.maps[i] = &t.shadowMaps[i];
      held.keys[i] = t.shadowKeys[i];
    }
    return held;
  }
  // After the sample's commands completed: its images may be reused.
  static void commit(RenderTarget::Impl& t, const SampleKeys& keys) {
    t.sceneKey = keys.scene;
    t.sceneSample = keys.sceneSample;
    t.sceneColumns = keys.columns;
    for (size_t i = 0; i < keys.shadows.size(); ++i)
      if (keys.shadows[i]) t.shadowKeys[i] = keys.shadows[i];
  }

  void submitAndWait(const vk::raii::CommandBuffer& cmd, const vk::raii::Fence& fence) const {
    vk::CommandBufferSubmitInfo cmdInfo{.commandBuffer = *cmd};
    ctx.queue().submit2(vk::SubmitInfo2{.commandBufferInfoCount = 1, .pCommandBufferInfos = &cmdInfo}, *fence);
    if (ctx.device().waitForFences(*fence, VK_TRUE, UINT64_MAX) != vk::Result::eSuccess)
      throw RendererError("waiting for the frame's fence failed");
    ctx.device().resetFences(*fence);
  }
};

std::unique_ptr<Renderer> Renderer::create(const RendererConfig& config) {
  std::filesystem::path assetDir = resolveAssetDir(config.assetDir);
  verifyAssets(assetDir);
  const auto dir = assetDir / "LeePerrySmith";
  MeshData headMesh = loadGltfMesh(dir / "LeePerrySmith.glb");
  // The maps were authored for three.js, which flips images on upload (flipY): v = 0 is the
  // image's bottom row. Flipping the rows once here keeps the mesh's UVs (and the tangent
  // frames computed from them, which the normal map's green-up convention expects) as they are.
  ImageData albedo = flipRows(loadImage(dir / "Map-COL.jpg"));
  ImageData normal = flipRows(loadImage(dir / "Infinite-Level_02_Tangent_SmoothUV.jpg"));
  ImageData specular = flipRows(loadImage(dir / "Map-SPEC.jpg"));
  try {
    auto impl = std::make_unique<Impl>(config, headMesh, albedo, normal, specular);
    impl->profilePassCpu = config.profilePassCpu;
    impl->restrictPost = !config.postFullFrame;
    return std::unique_ptr<Renderer>(new Renderer(std::move(impl)));
  } catch (const vk::SystemError& e) {
    throw RendererError(std::string("Vulkan initialisation failed: ") + e.what());
  }
}

Renderer::Renderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Renderer::~Renderer() {
  // A lost device makes waitIdle throw; a destructor must not (it would terminate the process
  // that is trying to exit cleanly).
  try {
    if (impl_) impl_->ctx.device().waitIdle();
  } catch (const vk::SystemError&) {
  }
}

std::unique_ptr<RenderTarget> Renderer::createTarget(uint32_t width, uint32_t height) {
  if (width < kMinSize || width > kMaxSize)
    throw std::invalid_argument("width " + std::to_string(width) + " is outside " + std::to_string(kMinSize) +
                                ".." + std::to_string(kMaxSize));
  if (height < kMinSize || height > kMaxSize)
    throw std::invalid_argument("height " + std::to_string(height) + " is outside " + std::to_string(kMinSize) +
                                ".." + std::to_string(kMaxSize));
  try {
    return std::unique_ptr<RenderTarget>(new RenderTarget(std::make_unique<RenderTarget::Impl>(impl_->ctx, width, height)));
  } catch (const vk::SystemError& e) {
    throw RendererError(std::string("cannot create a ") + std::to_string(width) + "x" + std::to_string(height) +
                        " render target: " + e.what());
  }
}

Renderer::Impl::SampleKeys Renderer::Impl::beginSample(RenderTarget::Impl& t, const RenderParams& params, uint32_t k,
                                                       bool interactive, const GpuModel* model,
                                                       gpu::FrameUniforms& uniforms,
                                                       std::optional<ShownColumns> columns) {
  const float aspect = float(t.extent.width) / float(t.extent.height);
  const glm::vec2 jitter = cameraJitterPx(k);
  // A larger model widens the shadow frusta to its bounding sphere (the head's stay as they were).
  // (the sphere and the teapot, beside it, reach 12 cm past its sides)
  const bool objects = params.scene.sphere || params.scene.teapot;
  const float casterRadius =
      model ? std::max(kShadowCasterRadius, model->radius * float(params.scene.modelScale) + (objects ? 0.13f : 0.0f))
            : kShadowCasterRadius;
  uniforms = makeFrameUniforms(params, aspect, jitter * 2.0f / glm::vec2(t.extent.width, t.extent.height), casterRadius);
  uniforms.sampleJitter = glm::vec4(shadowJitterTexels(k), 0.0f, 0.0f);
  uniforms.maps.z = specularMapScale;
  std::memcpy(t.frameUniforms.mapped, &uniforms, sizeof(uniforms));
  t.frameUniforms.flush(ctx.device());
  updateKernel(ctx, t, params.sss);

  // Invalid until this sample has completed: a failed frame leaves nothing to reuse.
  SampleKeys keys;
  keys.scene = withModel(sceneKeyOf(params), model);
  // An interactive frame's G-buffer is of the cheaper tier: never reused for a still.
  keys.sceneSample = interactive ? kInteractiveSample : k;
  keys.columns = columns;
  keys.sceneReused = t.sceneKey && *t.sceneKey == keys.scene && t.sceneSample == k && t.sceneColumns == keys.columns;
  t.sceneKey.reset();
  return keys;
}

Renderer::Impl::ShadowMaps Renderer::Impl::recordScene(FrameRecorder& rec, RenderTarget::Impl& t,
                                                       const RenderParams& params, const gpu::FrameUniforms& uniforms,
                                                       SampleKeys& keys, bool interactive, const GpuModel* model,
                                                       const ShadowMaps* shared, vkx::Image* diffuseB) {
  std::vector<GBufferPass::Draw> draws;
  std::vector<ShadowPass::Caster> casters;
  if (model) {
    const glm::mat4 m = model->modelMatrix(params.scene.modelScale);
    for (const GpuModel::Primitive& prim : model->primitives) {
      const ModelMaterial& mat = model->materials[prim.material];
      const bool skin = isSkinMaterial(mat, params.scene.skinMaterials);
      const vkx::Image* base = model->image(mat.baseColorTexture, true);
      const vkx::Image* normal = model->image(mat.normalTexture, false);
      if (!base) base = &white;
      if (!normal) normal = &flatNormal;
      gpu::ObjectConstants constants = materialConstants(mat, skin, m);
      const vkx::Image* metalRough = model->image(mat.metallicRoughnessTexture, false);
      const vkx::Image* occlusion = model->image(mat.occlusionTexture, false);
      if (!metalRough) constants.textures.y = 0.0f;
      if (!occlusion) constants.textures.x = 0.0f;
      constants.textures.z = prim.fileTangents ? 1.0f : 0.0f;
      draws.push_back({&prim.mesh, constants, base, normal, metalRough, occlusion});
      const bool masked = constants.surface.z > 0.0f;
      casters.push_back({&prim.mesh, m, masked ? base : nullptr, constants.surface.z, mat.baseColorFactor.a});
    }
  } else {
    // The built-in head: skin, its specular map in the normal map's alpha.
    draws.push_back({&head, headConstants(), &albedo, &normalMap});
    casters.push_back({&head, headModel});
  }
  // Beside the model (as beside the head): their places follow its width.
  const glm::mat4 sphereModel = model ? sphereModelMatrix(model->halfWidth * float(params.scene.modelScale))
                                      : sphereModelMatrix();
  const glm::mat4 teapotModel = model ? teapotModelMatrix(model->halfWidth * float(params.scene.modelScale))
                                      : teapotModelMatrix();
  if (params.scene.sphere) {
    draws.push_back({&sphere, {sphereModel, glm::vec4(kSphereColor, 1.0f), glm::vec4(0.0f)}, &white, &flatNormal});
    casters.push_back({&sphere, sphereModel});
  }
  if (params.scene.teapot) {
    draws.push_back({&teapot, {teapotModel, glm::vec4(kTeapotColor, 1.0f), glm::vec4(0.0f)}, &white, &flatNormal});
    casters.push_back({&teapot, teapotModel});
  }

  ShadowMaps used;
  used.maps = {&noShadow, &noShadow, &noShadow};
  auto lights = rigLights(params);
  for (size_t i = 0; i < lights.size(); ++i) {
    if (!lights[i].shadow) continue;
    RenderTarget::Impl::ShadowKey key{uniforms.lights[i].shadowViewProj, params.scene.sphere, params.scene.teapot,
                                      uint32_t(params.shadows.mapSize), model ? model->serial : 0,
                                      model ? params.scene.modelScale : 1.0};
    used.keys[i] = key;
    if (shared && shared->keys[i] == key) {
      used.maps[i] = shared->maps[i];
      continue;
    }
    used.maps[i] = &t.shadowMap(ctx, i, uint32_t(params.shadows.mapSize));
    // A camera drag moves no light: the map from the last frame is still right.
    keys.shadows[i] = key;
    if (t.shadowKeys[i] == key) continue;
    t.shadowKeys[i].reset();
    shadows.record(rec, *used.maps[i], key.viewProj, casters, "shadow_" + std::to_string(i), *textureSampler);
    ++keys.shadowMapsRendered;
  }
  gbuffer.record(rec, t, samplers(), draws, uniforms, kBackgroundColor, used.maps, interactive, diffuseB);
  return used;
}

PixelRect Renderer::Impl::sssRect(const RenderTarget::Impl& t, const RenderParams& params, const GpuModel* model,
                                  std::optional<ShownColumns> shown) const {
  if (!params.sss.enabled || params.sss.width <= 0.0) return {};
  const bool reference = params.sss.quality == SssQuality::Reference;
  const bool separable = !reference && params.sss.mode == SssMode::Separable;
  const float reachMm = reference   ? SssReferencePass::passReachMm()
                        : separable ? t.kernelReachMm
                                    : SssSixGaussianPass::passReachMm();
  PixelRect rect;
  glm::vec2 reachPx;
  if (model) {
    const ModelBoxes skin = modelBoxes(*model, params, true);
    rect = sssPixelRect(params, t.extent.width, t.extent.height, skin.corners, skin.triangles, reachMm, &reachPx);
  } else {
    rect = sssPixelRect(params, t.extent.width, t.extent.height, headPositions, headTriangles, reachMm, &reachPx);
  }
  // (reachPx: reachMm at the nearest skin, plus 2 pixels)
  if (shown && !reference)
    rect = restrictToShownColumns(rect, *shown, t, separable, reachMm > 0.0f ? (reachPx.x - 2.0f) / reachMm : 0.0f);
  return rect;
}

void Renderer::Impl::recordSss(FrameRecorder& rec, RenderTarget::Impl& t, vkx::Image& geometryDepth,
                               const RenderParams& params, uint32_t k, const GpuModel* model,
                               std::optional<ShownColumns> shown) {
  const PixelRect rect = sssRect(t, params, model, shown);
  if (rect.empty()) return;
  const float aspect = float(t.extent.width) / float(t.extent.height);
  const Samplers s = samplers();
  glm::vec2 uvPerMm = sssUvPerMm(params, aspect);
  float reject = params.sss.followSurface ? followSurfaceRejectPerMetre(params.sss) : 0.0f;
  // Reference quality replaces the mode's kernel (sss.mode and sss.samples are ignored).
  if (params.sss.quality == SssQuality::Reference) {
    t.sixGaussianScratch(ctx);
    sssReference.record(rec, t, s, uvPerMm, reject, rect);
  } else if (params.sss.mode == SssMode::Separable) {
    sssSeparable.record(rec, t, geometryDepth, s, uvPerMm, params.sss.samples, reject, rect, sssTapShift(k));
  } else {
    t.sixGaussianScratch(ctx);
    sssSixGaussian.record(rec, t, s, uvPerMm, reject, rect);
  }
}

uint64_t Renderer::Impl::recordPost(FrameRecorder& rec, RenderTarget::Impl& t, const RenderParams& params,
                                    const GpuModel* model, PixelRect geometry,
                                    const std::optional<ShownColumns>& columns) {
  const Samplers s = samplers();
  float sigmaPixels = float(params.bloom.radius) * float(t.extent.height) / 720.0f;
  // Outside the geometry and what SSS wrote the frame is the background (postRects); that
  // holds only while the background's bright pass gives 0.
  const bool bloomOn = params.bloom.enabled;
  const float backgroundLuminance = glm::dot(kBackgroundColor, glm::vec3(0.2126f, 0.7152f, 0.0722f));
  const bool backgroundDark = !bloomOn || backgroundLuminance < 0.99f * float(params.bloom.threshold);
  std::optional<PostRects> rects;
  if (restrictPost && backgroundDark) {
    // The separable blurs write only pixels with geometry (drawFullscreenTriangleOnGeometry);
    // the six-Gaussian and reference passes write all of their rectangle.
    const bool sssOnGeometry = params.sss.quality != SssQuality::Reference && params.sss.mode == SssMode::Separable;
    const PixelRect content = sssOnGeometry ? geometry : unitedRect(geometry, sssRect(t, params, model, columns));
    rects = postRects(content, t.extent.width, t.extent.height, t.bloomExtent.width, t.bloomExtent.height, bloomOn,
                      sigmaPixels);
  }
  auto vkRect = [](PixelRect r) { return vk::Rect2D{{r.x, r.y}, {r.width, r.height}}; };
  std::optional<BloomPass::Area> bloomArea;
  if (rects) bloomArea = BloomPass::Area{vkRect(rects->bright), vkRect(rects->bloom)};
  vkx::Image& bloomImage = bloomOn ? bloom.record(rec, t, s, t.diffuse, float(params.bloom.threshold), sigmaPixels,
                                                  bloomArea)
                                   : bloom.recordCleared(rec, t);
  const std::optional<vk::Rect2D> area = columns ? std::optional(compositeArea(*columns, t.extent)) : std::nullopt;
  const std::optional<vk::Rect2D> shaded = rects ? std::optional(vkRect(rects->composite)) : std::nullopt;
  return composite.record(rec, t, s, t.diffuse, bloomImage, params.debug.view,
                          bloomOn ? float(params.bloom.intensity) : 0.0f, params.post, area, shaded, kBackgroundColor);
}

Frame Renderer::render(RenderTarget& target, const RenderParams& params, const FrameOptions& options) {
  Impl& r = *impl_;
  RenderTarget::Impl& t = *target.impl_;
  try {
    const uint32_t samples = std::clamp(options.samples, 1u, kMaxSamples);
    // Stills accumulate every sample (the first included), so that refinement can continue
    // from them; interactive frames are transient and accumulate nothing.
    const bool accumulate = !options.interactive;
    const GpuModel* model = r.gpuModel(options.model);

    // A comparison renders side B (A with compare.b applied) into t.compareB for the same
    // camera and samples, and merges it into the right of the split before readback.
    const bool compare = params.compare.enabled;
    RenderParams paramsB;
    if (compare) {
      if (auto error = compareSideB(params, paramsB)) throw std::invalid_argument(error->message);
      if (!t.compareB) t.compareB = std::make_unique<RenderTarget::Impl>(r.ctx, t.extent.width, t.extent.height, false);
    } else {
      t.compareB.reset();  // the previous frame has completed: nothing uses its images
    }
    struct Side {
      RenderTarget::Impl* t;
      const RenderParams* params;
      const char* passPrefix;
      RenderParams key;   // what its accumulation holds samples of
      uint32_t first = 0; // the samples its target already holds of this state
      Impl::SampleKeys keys;
      std::optional<ShownColumns> columns;  // a comparison's side: the columns its SSS covers
      PixelRect geometry;  // antiAliasingRect: the same for every sample (no jitter in it)
    };
    std::vector<Side> sides{{&t, &params, "", withModel(accumulationKeyOf(params), model)}};
    if (compare) {
      sides.push_back({t.compareB.get(), &paramsB, "b_", withModel(accumulationKeyOf(paramsB), model)});
      const int32_t split = int32_t(splitColumn(params.compare.split, t.extent.width));
      const std::array<std::pair<int32_t, int32_t>, 2> shown{{{0, split}, {split, int32_t(t.extent.width)}}};
      for (size_t i = 0; i < 2; ++i) {
        Side& side = sides[i];
        const RenderTarget::Impl& st = *side.t;
        const RenderParams& sp = *side.params;
        const ShownColumns want{shown[i].first, shown[i].second, sp.bloom.enabled, sp.bloom.radius,
                                sp.post.aa == AntiAliasing::Fxaa};
        // Each side blurs only the columns it shows (and what reads them), unless its target
        // holds this very state (a refined still's samples, or its scene) blurred for other
        // columns or for all: then the split line is what moved, and the side renders (once) or
        // keeps every column, so that moving the line further is a merge, not a render.
        const bool heldSamples = st.accumKey && *st.accumKey == side.key && st.accumSamples > 0;
        const bool heldScene = st.sceneKey && *st.sceneKey == withModel(sceneKeyOf(sp), model);
        const std::optional<ShownColumns>& held = heldSamples ? st.accumColumns : st.sceneColumns;
        if (!(heldSamples || heldScene) || held == want) side.columns = want;
      }
    }
    for (Side& side : sides) {
      const RenderTarget::Impl& st = *side.t;
      side.geometry = r.antiAliasingRect(*side.params, st, model);
      if (accumulate && samples > 1 && st.accumKey && *st.accumKey == side.key && st.accumSamples <= samples &&
          st.accumColumns == side.columns)
        side.first = st.accumSamples;
    }
    // The samples both sides already hold are kept; if they hold different counts, both start again.
    uint32_t first = sides[0].first;
    for (const Side& side : sides)
      if (side.first != first) first = 0;
    if (!accumulate || first == 0)
      for (Side& side : sides) {
        side.t->accumKey.reset();
        side.t->accumSamples = 0;
        side.t->firstSampleInLdr = false;
      }

    Frame frame;
    frame.width = t.extent.width;
    frame.height = t.extent.height;
    frame.samples = samples;
    frame.sceneReused = first < samples;  // and'ed over the samples rendered below
    frame.compared = compare;
    const double msPerTick = r.ctx.timestampPeriodNs() * 1e-6;
    auto addTimings = [&](const FrameRecorder& rec, const std::vector<double>& passCpu) {
      uint32_t count = rec.timestampCount();
      auto [result, stamps] = t.queries.getResults<uint64_t>(0, count, count * sizeof(uint64_t), sizeof(uint64_t),
                                                             vk::QueryResultFlagBits::e64 | vk::QueryResultFlagBits::eWait);
      (void)result;
      for (uint32_t i = 0; i + 1 < count; ++i) {
        const double ms = double(stamps[i + 1] - stamps[i]) * msPerTick;
        const std::string& name = rec.passNames()[i];
        const double cpu = i < passCpu.size() ? passCpu[i] : 0.0;
        // Several samples in one call: one entry per pass name, the samples' times summed.
        auto it = std::find_if(frame.passes.begin(), frame.passes.end(), [&](const PassTiming& p) { return p.name == name; });
        if (it == frame.passes.end()) frame.passes.push_back({name, ms, cpu});
        else it->gpuMs += ms, it->cpuMs += cpu;
        if (name == "readback") frame.readbackMs += ms;
        else frame.gpuMs += ms;
      }
    };

    // One submission per sample: each sample's uniforms and kernel are written before it is
    // recorded, and the timestamp pool holds one sample's passes. The last one also resolves the
    // accumulated mean (more than one sample) and reads the image back.
    const bool readback = options.readback;
    for (uint32_t k = first; k < samples || (k == samples && first == samples); ++k) {
      const bool renders = k < samples;  // false: the target already holds every sample asked for
      const bool last = k + 1 >= samples;
      const auto& cmd = t.cmd;
      // A sample is one command buffer, or several when it is cut (pass profiling, giving way):
      // what is recorded so far runs to its fence, then recording goes on in a fresh one.
      auto beginCommands = [&] {
        cmd.reset();
        cmd.begin({.flags = vk::CommandBufferUsageFlagBits::eOneTimeSubmit});
      };
      auto runRecorded = [&] {
        cmd.end();
        r.submitAndWait(cmd, t.fence);
      };
      beginCommands();
      std::vector<double> passCpu;
      double cpuMark = processCpuMs();
      std::function<void(const std::string&)> afterPass;
      // (with valgrind --instr-atstart=no, start-up and its shader compiles run uninstrumented)
      if (r.profilePassCpu) SSS_CALLGRIND_START();
      if (r.profilePassCpu)
        afterPass = [&](const std::string& pass) {
          runRecorded();
          SSS_CALLGRIND_DUMP(pass.c_str());
          beginCommands();
          const double now = processCpuMs();
          passCpu.push_back(now - cpuMark);
          cpuMark = now;
        };
      FrameRecorder rec(cmd, *t.queries, RenderTarget::Impl::kMaxTimestamps, afterPass);
      // Between the parts of a sample that may give way: what is recorded so far runs, then
      // the caller is asked. Nothing committed yet (keys, accumulation) has been touched: the
      // scene's keys were reset by beginSample, so the next frame renders the scene again.
      const bool mayGiveWay = renders && options.interrupted && sides.size() == 1;
      auto givesWay = [&] {
        if (!mayGiveWay) return false;
        runRecorded();
        if (options.interrupted()) return true;
        beginCommands();
        return false;
      };
      auto gaveWay = [&] {
        frame.interrupted = true;
        frame.rgba = nullptr;
        return frame;
      };
      // A still of one sample is not accumulated: most stills are never refined, and its
      // composite stays in `ldr` (FXAA writes only the output), which refinement's second
      // sample first adds to the mean, before its own composite overwrites it.
      const bool deferFirst = accumulate && k == 0 && samples == 1;
      if (renders) {
        std::array<gpu::FrameUniforms, 2> uniforms{};
        for (size_t i = 0; i < sides.size(); ++i)
          sides[i].keys =
              r.beginSample(*sides[i].t, *sides[i].params, k, options.interactive, model, uniforms[i], sides[i].columns);
        // Side B takes A's G-buffer when its own would be the same image (the same objects,
        // lights, shadows and skin, equal G-buffer uniforms: camera, jitter, transmittance),
        // or one that differs only in transmittance: then A's G-buffer pass also writes B's
        // diffuse, with B's transmittance in A's uniforms (transmit.zw).
        const bool shareGBuffer = compare && !sides[0].keys.sceneReused && !sides[1].keys.sceneReused &&
                                  gbufferKeyOf(params) == gbufferKeyOf(paramsB) &&
                                  sameButTransmittance(uniforms[0], uniforms[1]);
        const bool writeDiffuseB = shareGBuffer && uniforms[0].transmit != uniforms[1].transmit;
        if (writeDiffuseB) {
          uniforms[0].transmit.z = uniforms[1].transmit.x;
          uniforms[0].transmit.w = uniforms[1].transmit.y;
          std::memcpy(t.frameUniforms.mapped, &uniforms[0], sizeof(uniforms[0]));
          t.frameUniforms.flush(r.ctx.device());
        }
        frame.gbufferShared = frame.gbufferShared || shareGBuffer;
        Impl::ShadowMaps mapsA = r.heldShadowMaps(t);
        frame.compositePixels = 0;
        for (size_t i = 0; i < sides.size(); ++i) {
          Side& side = sides[i];
          RenderTarget::Impl& st = *side.t;
          rec.setPassPrefix(side.passPrefix);
          if (accumulate && k == 1 && st.firstSampleInLdr) r.accumulation.accumulate(rec, st, r.samplers(), 1);
          if (!side.keys.sceneReused) {
            if (i == 0)
              mapsA = r.recordScene(rec, st, *side.params, uniforms[i], side.keys, options.interactive, model, nullptr,
                                    writeDiffuseB ? &t.compareB->diffuse : nullptr);
            else if (!shareGBuffer)
              r.recordScene(rec, st, *side.params, uniforms[i], side.keys, options.interactive, model, &mapsA);
            // (before A's SSS blurs its diffuse in place)
            if (i == 0 && shareGBuffer) recordSceneCopy(rec, t, *t.compareB, !writeDiffuseB);
            if (givesWay()) return gaveWay();
            // (side B sharing A's G-buffer has no depth of its own: A's tells where geometry is)
            r.recordSss(rec, st, i == 1 && shareGBuffer ? t.depth : st.depth, *side.params, k, model, side.keys.columns);
            if (givesWay()) return gaveWay();
          }
          frame.compositePixels += r.recordPost(rec, st, *side.params, model, side.geometry, side.columns);
          if (accumulate && !deferFirst) r.accumulation.accumulate(rec, st, r.samplers(), k + 1);
          frame.sceneReused = frame.sceneReused && side.keys.sceneReused;
          frame.shadowMapsRendered += side.keys.shadowMapsRendered;
        }
      }
      const vkx::Buffer* readbackBuffer = nullptr;
      if (last && readback) {
        for (Side& side : sides) {
          rec.setPassPrefix(side.passPrefix);
          const RenderParams& sp = *side.params;
          if (samples > 1) r.accumulation.resolve(rec, *side.t, r.samplers());
          else if (sp.post.aa == AntiAliasing::Fxaa && sp.debug.view == DebugView::Final) {
            const PixelRect rect = shownPart(side.geometry, side.columns);
            if (!side.columns || !rect.empty()) r.fxaa.record(rec, *side.t, r.samplers(), rect);
          }
        }
        rec.setPassPrefix("");
        if (compare) recordMerge(rec, t, *t.compareB, splitColumn(params.compare.split, t.extent.width));
        readbackBuffer = &t.readback[t.nextReadback];
        recordReadback(rec, t, *readbackBuffer);
      }
      cmd.end();
      auto submitted = std::chrono::steady_clock::now();
      r.submitAndWait(cmd, t.fence);
      frame.submitToFenceMs += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - submitted).count();
      addTimings(rec, passCpu);
      // Completed: what the images now hold may be reused by the next sample or frame.
      for (Side& side : sides) {
        if (!renders) break;
        r.commit(*side.t, side.keys);
        if (accumulate) {
          side.t->accumKey = side.key;
          side.t->accumColumns = side.columns;
          side.t->accumSamples = k + 1;
          side.t->firstSampleInLdr = deferFirst;
        }
      }
      if (readbackBuffer) {
        readbackBuffer->invalidate(r.ctx.device());
        t.nextReadback ^= 1u;
        frame.rgba = static_cast<const uint8_t*>(readbackBuffer->mapped);
      }
      if (!renders) break;
    }
    return frame;
  } catch (const vk::SystemError& e) {
    throw RendererError(std::string("rendering failed: ") + e.what());
  }
}

std::string Renderer::deviceName() const { return impl_->ctx.properties().deviceName.data(); }
std::string Renderer::deviceType() const { return vkx::Context::typeName(impl_->ctx.properties().deviceType); }
uint64_t Renderer::validationMessageCount() const { return impl_->ctx.validationMessageCount(); }
size_t Renderer::gpuModelCount() const { return impl_->models.size(); }
uint64_t Renderer::gpuModelBytes() const {
  uint64_t bytes = 0;
  for (const auto& [key, entry] : impl_->models) bytes += entry.gpu.deviceBytes;
  return bytes;
}

}  // namespace sss
