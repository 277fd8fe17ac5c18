// Renderer facade (see renderer.h): builds the Vulkan context, the shared scene (meshes,
// textures, samplers) and every pass once, and renders a frame into a client's RenderTarget in
// two steps: planFrame decides (frame_plan.h: which sides, samples and passes, what is reused),
// Renderer::Impl::record records and runs that plan (frame_recording.cpp):
//   shadow maps -> gbuffer -> SSS (separable, six-Gaussian or reference) -> bloom -> composite
//   -> FXAA or accumulate / resolve -> readback,
// and for an A/B comparison side B's chain into a second set of images (sharing A's shadow maps
// and G-buffer where they would be equal), merged right of the split line before readback.
#include "renderer.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <utility>
#include <future>

#include "mipmaps.h"
#include "renderer_impl.h"
#include "scene/assets.h"
#include "scene/gltf_loader.h"
#include "scene/occlusion.h"
#include "scene/procedural.h"
#include "view_setup.h"

namespace sss {
namespace {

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

vk::raii::Sampler makeTrilinearSampler(const vk::raii::Device& device) {
  return vk::raii::Sampler(device, vk::SamplerCreateInfo{.magFilter = vk::Filter::eLinear,
                                                         .minFilter = vk::Filter::eLinear,
                                                         .mipmapMode = vk::SamplerMipmapMode::eLinear,
                                                         .addressModeU = vk::SamplerAddressMode::eClampToEdge,
                                                         .addressModeV = vk::SamplerAddressMode::eClampToEdge,
                                                         .addressModeW = vk::SamplerAddressMode::eClampToEdge,
                                                         .maxLod = VK_LOD_CLAMP_NONE});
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

std::vector<glm::vec3> worldPositions(const MeshData& mesh, const glm::mat4& model) {
  std::vector<glm::vec3> out;
  out.reserve(mesh.vertices.size());
  for (const Vertex& v : mesh.vertices) out.push_back(glm::vec3(model * glm::vec4(v.position, 1.0f)));
  return out;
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

}  // namespace

Renderer::Impl::Impl(const RendererConfig& config, const MeshData& headMesh, const ImageData& albedoImage,
                     const ImageData& normalImage, const ImageData& specularImage)
    : ctx({.device = config.device, .validation = config.validation,
           .printValidationMessages = config.printValidationMessages}),
      uploadPool(ctx.device(), vk::CommandPoolCreateInfo{.flags = vk::CommandPoolCreateFlagBits::eTransient,
                                                         .queueFamilyIndex = ctx.queueFamily()}),
      linearClamp(makeSampler(ctx.device(), vk::Filter::eLinear, vk::SamplerAddressMode::eClampToEdge, false)),
      nearestClamp(makeSampler(ctx.device(), vk::Filter::eNearest, vk::SamplerAddressMode::eClampToEdge, false)),
      textureSampler(makeSampler(ctx.device(), vk::Filter::eLinear, vk::SamplerAddressMode::eRepeat, true)),
      shadowSampler(makeCompareSampler(ctx.device())),
      environmentSampler(makeTrilinearSampler(ctx.device())),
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
      splitSumTable(uploadDfgTable(ctx, uploadPool)),
      noEnvironment(uploadBlackCube(ctx, uploadPool)),
      specularMapScale(meanNormalisation(specularImage)),
      shadows(ctx),
      gbuffer(ctx),
      sssSeparable(ctx),
      sssSixGaussian(ctx),
      sssReference(ctx),
      bloom(ctx),
      background(ctx),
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

const GpuModel* Renderer::Impl::gpuModel(const std::shared_ptr<const ModelData>& model) {
  for (auto it = models.begin(); it != models.end();)
    it = it->second.source.expired() ? models.erase(it) : std::next(it);
  if (!model) return nullptr;
  auto it = models.find(model.get());
  if (it == models.end())
    it = models.emplace(model.get(), ModelEntry{model, uploadModel(ctx, uploadPool, *model, nextModelSerial++)}).first;
  return &it->second.gpu;
}

const GpuEnvironment* Renderer::Impl::gpuEnvironment(const std::shared_ptr<const Environment>& environment) {
  for (auto it = environments.begin(); it != environments.end();)
    it = it->second.source.expired() ? environments.erase(it) : std::next(it);
  if (!environment) return nullptr;
  auto it = environments.find(environment.get());
  if (it == environments.end())
    it = environments
             .emplace(environment.get(),
                      EnvironmentEntry{environment, uploadEnvironment(ctx, uploadPool, *environment,
                                                                      nextEnvironmentSerial++, environmentReference)})
             .first;
  return &it->second.gpu;
}

const vkx::Image& Renderer::Impl::specularAtLod(const Environment& environment, SunMode sun, float lod) {
  constexpr size_t kKept = 4;
  std::vector<EnvironmentEntry::AtLod>& kept = environments.at(&environment).specularAtLod;
  const uint64_t use = ++specularAtLodUses;
  for (EnvironmentEntry::AtLod& one : kept)
    if (one.sun == sun && one.lod == lod) {
      one.lastUse = use;
      return one.image;
    }
  uint32_t size = 0;
  const std::vector<float> faces = sss::specularAtLod(environment.prefiltered(sun), lod, size);
  const std::span<const float> levels[] = {faces};
  EnvironmentEntry::AtLod made{sun, lod,
                               vkx::uploadFloatImage(ctx, uploadPool, size, size, true, levels,
                                                     "environment_specular_at_lod"),
                               use};
  if (kept.size() < kKept) return kept.emplace_back(std::move(made)).image;
  auto oldest = std::min_element(kept.begin(), kept.end(),
                                 [](const auto& a, const auto& b) { return a.lastUse < b.lastUse; });
  *oldest = std::move(made);
  return oldest->image;
}

void Renderer::Impl::startOcclusionBake() {
  std::call_once(occlusionStarted, [this] {
    occlusionBake = std::async(std::launch::async, [head = std::move(occlusionHead)]() mutable {
      std::array<MeshData, 3> meshes{std::move(head), makeUvSphere(), makeTeapot()};
      for (MeshData& mesh : meshes) {
        MeshData* one[] = {&mesh};
        bakeOcclusion(one);
      }
      return meshes;
    });
  });
}

void Renderer::Impl::ensureOcclusion() {
  if (occlusionUploaded) return;
  startOcclusionBake();
  std::array<MeshData, 3> meshes = occlusionBake.get();
  // No frame is in flight between two renders: the old buffers can go.
  head = upload(ctx, uploadPool, meshes[0]);
  sphere = upload(ctx, uploadPool, meshes[1]);
  teapot = upload(ctx, uploadPool, meshes[2]);
  occlusionUploaded = true;
}

Renderer::Impl::SceneDraws Renderer::Impl::sceneDraws(const RenderParams& params, const GpuModel* model) const {
  std::vector<GBufferPass::Draw> draws;
  std::vector<ShadowPass::Caster> casters;
  if (model) {
    const glm::mat4 m = model->shape.modelMatrix(params.scene.modelScale);
    for (size_t i = 0; i < model->primitives.size(); ++i) {
      const GpuModel::Primitive& prim = model->primitives[i];
      const ModelMaterial& mat = model->shape.materials[model->shape.parts[i].material];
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
  const glm::mat4 sphereModel = model ? sphereModelMatrix(model->shape.halfWidth * float(params.scene.modelScale))
                                      : sphereModelMatrix();
  const glm::mat4 teapotModel = model ? teapotModelMatrix(model->shape.halfWidth * float(params.scene.modelScale))
                                      : teapotModelMatrix();
  if (params.scene.sphere) {
    draws.push_back({&sphere, {sphereModel, glm::vec4(kSphereColor, 1.0f), glm::vec4(0.0f)}, &white, &flatNormal});
    casters.push_back({&sphere, sphereModel});
  }
  if (params.scene.teapot) {
    draws.push_back({&teapot, {teapotModel, glm::vec4(kTeapotColor, 1.0f), glm::vec4(0.0f)}, &white, &flatNormal});
    casters.push_back({&teapot, teapotModel});
  }
  return {std::move(draws), std::move(casters)};
}

void Renderer::Impl::submitAndWait(const vk::raii::CommandBuffer& cmd, const vk::raii::Fence& fence) const {
  vk::CommandBufferSubmitInfo cmdInfo{.commandBuffer = *cmd};
  ctx.queue().submit2(vk::SubmitInfo2{.commandBufferInfoCount = 1, .pCommandBufferInfos = &cmdInfo}, *fence);
  if (ctx.device().waitForFences(*fence, VK_TRUE, UINT64_MAX) != vk::Result::eSuccess)
    throw RendererError("waiting for the frame's fence failed");
  ctx.device().resetFences(*fence);
}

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
    // Baked only once an environment is asked for (prepareEnvironmentLighting).
    impl->occlusionHead = std::move(headMesh);
    impl->restrictPost = !config.postFullFrame;
    impl->environmentReference = config.environmentReference;
    return std::unique_ptr<Renderer>(new Renderer(std::move(impl)));
  } catch (const vk::SystemError& e) {
    throw RendererError(std::string("Vulkan initialisation failed: ") + e.what());
  }
}

Renderer::Renderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

void Renderer::prepareEnvironmentLighting() { impl_->startOcclusionBake(); }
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

Frame Renderer::render(RenderTarget& target, const RenderParams& params, const FrameOptions& options) {
  Impl& r = *impl_;
  RenderTarget::Impl& t = *target.impl_;
  try {
    const GpuModel* model = r.gpuModel(options.model);
    const GpuEnvironment* environment = r.gpuEnvironment(options.environment);
    if (environment) r.ensureOcclusion();
    const FramePlan plan = planFrame(PlanInputs{
        .params = params,
        .request = {options.samples, options.readback, options.interactive, bool(options.interrupted)},
        .width = t.extent.width,
        .height = t.extent.height,
        .heldA = t.held,
        .heldB = t.compareB ? &t.compareB->held : nullptr,
        .scene = r.sceneShape(model),
        .config = {r.restrictPost, r.specularMapScale, r.environmentReference},
        .environment = environment ? options.environment.get() : nullptr,
        .environmentSerial = environment ? environment->serial : 0});
    return r.record(t, plan, options, model, environment);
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
