// G-buffer pass (see gbuffer_pass.h).
#include "passes/gbuffer_pass.h"

#include <algorithm>
#include <array>
#include <optional>

#include "scene/mesh.h"
#include "vk/pipelines.h"

namespace sss {
namespace {

const vkx::Binding kBindings[] = {{0, vk::DescriptorType::eUniformBuffer},
                                  {1, vk::DescriptorType::eCombinedImageSampler},
                                  {2, vk::DescriptorType::eCombinedImageSampler},
                                  {4, vk::DescriptorType::eCombinedImageSampler},
                                  {5, vk::DescriptorType::eCombinedImageSampler},
                                  {6, vk::DescriptorType::eCombinedImageSampler},
                                  {7, vk::DescriptorType::eCombinedImageSampler},
                                  {8, vk::DescriptorType::eCombinedImageSampler},
                                  {9, vk::DescriptorType::eCombinedImageSampler},
                                  {10, vk::DescriptorType::eCombinedImageSampler},
                                  {11, vk::DescriptorType::eCombinedImageSampler},
                                  {12, vk::DescriptorType::eCombinedImageSampler},
                                  {13, vk::DescriptorType::eCombinedImageSampler},
                                  {14, vk::DescriptorType::eCombinedImageSampler},
                                  {15, vk::DescriptorType::eCombinedImageSampler},
                                  {16, vk::DescriptorType::eCombinedImageSampler},
                                  {17, vk::DescriptorType::eCombinedImageSampler}};

vkx::PipelineBuilder& meshInput(vkx::PipelineBuilder&& builder) {
  using A = vk::VertexInputAttributeDescription;
  return builder.vertexInput(
      {{.binding = 0, .stride = sizeof(Vertex), .inputRate = vk::VertexInputRate::eVertex}},
      {A{.location = 0, .binding = 0, .format = vk::Format::eR32G32B32Sfloat, .offset = offsetof(Vertex, position)},
       A{.location = 1, .binding = 0, .format = vk::Format::eR32G32B32Sfloat, .offset = offsetof(Vertex, normal)},
       A{.location = 2, .binding = 0, .format = vk::Format::eR32G32Sfloat, .offset = offsetof(Vertex, uv)},
       A{.location = 3, .binding = 0, .format = vk::Format::eR32G32B32A32Sfloat, .offset = offsetof(Vertex, tangent)},
       A{.location = 4, .binding = 0, .format = vk::Format::eR32Sfloat, .offset = offsetof(Vertex, occlusion)}});
}

// Depth only, same vertex shader (its position is `precise`, so both passes rasterise the
// same depths and EQUAL passes exactly the front-most fragment); DEPTH_ONLY skips the outputs
// that only the shading pass reads.
vk::raii::Pipeline makeDepthPipeline(const vk::raii::Device& device, const vk::raii::PipelineLayout& layout) {
  vkx::SpecConstants spec;
  spec.add(int32_t(1));
  return meshInput(vkx::PipelineBuilder(device, "gbuffer.vert", "")).vertexSpec(spec).depthFormat(fmt::kDepth).build(layout);
}

// Depth for alpha-masked materials: the full vertex stage (the fragment stage needs the uv) and
// gbuffer_mask.frag, which cuts out the texels under the material's cutoff. Made on first use:
// the built-in head has no masked material.
vk::raii::Pipeline makeMaskDepthPipeline(const vk::raii::Device& device, const vk::raii::PipelineLayout& layout) {
  vkx::SpecConstants spec;
  spec.add(int32_t(0));
  return meshInput(vkx::PipelineBuilder(device, "gbuffer.vert", "gbuffer_mask.frag"))
      .vertexSpec(spec)
      .depthFormat(fmt::kDepth)
      .build(layout);
}

// `interactive`: the quality tier of frames shown while the view moves (gbuffer.frag's
// INTERACTIVE), cheaper shadow filtering; the still that follows restores the full one.
// `sideB`: gbuffer_compare.frag, a third target with a comparison's side-B diffuse. An
// environment: the _environment stages, whose vertex stage reads its irradiance at the vertex
// normal; with its sun (light slot gpu::kSunLight on), the _sun stages, whose vertex stage gives
// the sun's clip coordinates too. Each pipeline goes without the varyings it does not read,
// which would cost it interpolation.
vk::raii::Pipeline makePipeline(const vk::raii::Device& device, const vk::raii::PipelineLayout& layout,
                                const GBufferVariant& v) {
  vkx::SpecConstants vertex, fragment;
  vertex.add(int32_t(0)).add(int32_t((v.material & 16u) != 0 ? 1 : 0));  // DEPTH_ONLY, SKIN
  // In gbuffer_shading.glsl's constant_id order.
  fragment.add(int32_t(v.interactive ? 1 : 0)).add(int32_t(v.skinBrdf));
  for (int i = 0; i < gpu::kRigLights; ++i) fragment.add(int32_t(v.lights[size_t(i)]));
  fragment.add(int32_t(v.transmit ? 1 : 0)).add(int32_t(v.material));
  fragment.add(int32_t(v.lights[gpu::kSunLight])).add(int32_t(v.environment));
  const std::string stages = v.lights[gpu::kSunLight] != 0 ? "_sun" : v.environment != 0 ? "_environment" : "";
  const std::string fragmentStage = (v.sideB ? "gbuffer_compare" : "gbuffer") + stages + ".frag";
  return meshInput(vkx::PipelineBuilder(device, "gbuffer" + stages + ".vert", fragmentStage))
      .vertexSpec(vertex)
      .fragmentSpec(fragment)
      .colorFormats(v.sideB ? std::vector<vk::Format>{fmt::kHdr, fmt::kHdr, fmt::kHdr} : std::vector<vk::Format>{fmt::kHdr, fmt::kHdr})
      .depthFormat(fmt::kDepth)
      .depthEqualNoWrite()
      .build(layout);
}

}  // namespace

GBufferVariant GBufferVariant::of(const gpu::FrameUniforms& frame, const gpu::ObjectConstants& object, bool interactive,
                                  bool sideB) {
  // The same tests as the shader made on the uniforms before they were constants.
  GBufferVariant v;
  v.skinBrdf = frame.skin.y > 1.5f ? 2 : frame.skin.y > 0.5f ? 1 : 0;
  for (int i = 0; i < gpu::kMaxLights; ++i)
    v.lights[size_t(i)] = frame.lights[i].position.w < 0.5f ? 0 : frame.lights[i].color.w > 0.5f ? 2 : 1;
  v.transmit = frame.transmit.x > 0.5f || (sideB && frame.transmit.z > 0.5f);
  v.material = (object.surface.y >= 0.0f ? 1u : 0u) | (object.textures.y > 0.5f ? 2u : 0u) |
               (object.textures.x > 0.0f ? 4u : 0u) | (object.textures.z > 0.5f ? 8u : 0u) |
               (object.material.y > 0.5f ? 16u : 0u) | (object.material.w > 0.5f ? 32u : 0u) |
               (object.material.z > 0.5f ? 64u : 0u);
  v.interactive = interactive;
  v.sideB = sideB;
  v.environment = frame.envSettings.x > 1.5f ? 2 : frame.envSettings.x > 0.5f ? 1 : 0;
  return v;
}

uint32_t GBufferVariant::key() const {
  uint32_t k = material;                                          // bits 0-6
  k |= uint32_t(skinBrdf) << 7;                                   // bits 7-8
  for (size_t i = 0; i < lights.size(); ++i) k |= uint32_t(lights[i]) << (9 + 2 * i);  // bits 9-16
  k |= (transmit ? 1u : 0u) << 17 | (interactive ? 1u : 0u) << 18 | (sideB ? 1u : 0u) << 19;
  return k | uint32_t(environment) << 20;  // bits 20-21
}

GBufferPass::GBufferPass(const vkx::Context& ctx)
    : device_(ctx.device()),
      setLayout_(vkx::makePushDescriptorLayout(ctx.device(), kBindings)),
      layout_(vkx::makePipelineLayout(ctx.device(), setLayout_, sizeof(gpu::ObjectConstants))),
      depthPipeline_(makeDepthPipeline(ctx.device(), layout_)) {}

const vk::raii::Pipeline& GBufferPass::pipelineFor(const GBufferVariant& variant) {
  const uint32_t key = variant.key();
  auto it = pipelines_.find(key);
  if (it == pipelines_.end()) it = pipelines_.emplace(key, makePipeline(device_, layout_, variant)).first;
  return it->second;
}

void GBufferPass::prepare(const GBufferVariant& variant) { (void)pipelineFor(variant); }

void GBufferPass::record(FrameRecorder& rec, RenderTarget::Impl& t, const Samplers& samplers,
                         std::span<const Draw> draws, const gpu::FrameUniforms& frame, glm::vec3 bg,
                         std::span<vkx::Image* const, gpu::kMaxLights> shadowMaps,
                         const EnvironmentImages& environment, bool interactive, vkx::Image* diffuseB) {
  const auto& cmd = rec.cmd();
  std::array<vk::DescriptorImageInfo, gpu::kMaxLights> compare, raw;
  for (int i = 0; i < gpu::kMaxLights; ++i) {
    compare[i] = sampled(samplers.shadowCompare, *shadowMaps[i]);
    raw[i] = sampled(samplers.nearestClamp, *shadowMaps[i]);
  }
  vk::DescriptorBufferInfo ubo{.buffer = *t.frameUniforms.buffer, .offset = 0, .range = VK_WHOLE_SIZE};
  auto drawMesh = [&](const Draw& draw) {
    cmd.pushConstants<gpu::ObjectConstants>(*layout_, vk::ShaderStageFlagBits::eVertex | vk::ShaderStageFlagBits::eFragment,
                                            0, draw.constants);
    cmd.bindVertexBuffers(0, {*draw.mesh->vertices.buffer}, {vk::DeviceSize(0)});
    cmd.bindIndexBuffer(*draw.mesh->indices.buffer, 0, vk::IndexType::eUint32);
    cmd.drawIndexed(draw.mesh->indexCount, 1, 0, 0, 0);
  };

  // Depth pre-pass: the head overlaps itself (no back-face culling: the scan is open at the
  // neck), and on a CPU device every shaded fragment counts; after this pass the expensive
  // G-buffer shader runs once per covered pixel.
  beginDepthRendering(cmd, t.depth);
  cmd.bindPipeline(vk::PipelineBindPoint::eGraphics, *depthPipeline_);
  {
    vk::WriteDescriptorSet writes[] = {vkx::uniformBufferWrite(0, ubo)};
    cmd.pushDescriptorSetKHR(vk::PipelineBindPoint::eGraphics, *layout_, 0, writes);
  }
  auto masked = [](const Draw& draw) { return draw.constants.surface.z > 0.0f; };
  for (const auto& draw : draws)
    if (!masked(draw)) drawMesh(draw);
  if (std::any_of(draws.begin(), draws.end(), masked)) {
    if (!*maskDepthPipeline_) maskDepthPipeline_ = makeMaskDepthPipeline(device_, layout_);
    cmd.bindPipeline(vk::PipelineBindPoint::eGraphics, *maskDepthPipeline_);
    for (const auto& draw : draws) {
      if (!masked(draw)) continue;
      vk::DescriptorImageInfo albedo = sampled(samplers.texture, *draw.albedo);
      vk::WriteDescriptorSet writes[] = {vkx::uniformBufferWrite(0, ubo), vkx::sampledImageWrite(1, albedo)};
      cmd.pushDescriptorSetKHR(vk::PipelineBindPoint::eGraphics, *layout_, 0, writes);
      drawMesh(draw);
    }
  }
  cmd.endRendering();
  rec.endPass("depth_prepass");

  using L = ColorAttachment::Load;
  const vk::ClearColorValue background = diffuseClearValue(bg);
  const vk::ClearColorValue noSpecular{std::array<float, 4>{0, 0, 0, 1}};
  if (diffuseB) {
    beginRendering(cmd, {{&t.diffuse, L::Clear, background}, {&t.specular, L::Clear, noSpecular}, {diffuseB, L::Clear, background}},
                   &t.depth, DepthLoad::Keep);
  } else {
    beginRendering(cmd, {{&t.diffuse, L::Clear, background}, {&t.specular, L::Clear, noSpecular}}, &t.depth, DepthLoad::Keep);
  }
  std::optional<uint32_t> bound;
  for (const auto& draw : draws) {
    const GBufferVariant variant = GBufferVariant::of(frame, draw.constants, interactive, diffuseB != nullptr);
    if (bound != variant.key()) {
      cmd.bindPipeline(vk::PipelineBindPoint::eGraphics, *pipelineFor(variant));
      bound = variant.key();
    }
    vk::DescriptorImageInfo albedo = sampled(samplers.texture, *draw.albedo),
                            normal = sampled(samplers.texture, *draw.normalMap),
                            metalRough = sampled(samplers.texture, draw.metalRough ? *draw.metalRough : *draw.albedo),
                            occlusion = sampled(samplers.texture, draw.occlusion ? *draw.occlusion : *draw.albedo),
                            irradiance = sampled(samplers.linearClamp, *environment.irradiance),
                            // One bilinear read at the skin's roughness (its level made for it)
                            // instead of two levels filtered per pixel.
                            specular = (variant.material & 1u) != 0  // its own roughness
                                           ? sampled(samplers.environment, *environment.specular)
                                           : sampled(samplers.linearClamp, *environment.specularAtSkin),
                            dfg = sampled(samplers.linearClamp, *environment.dfg),
                            map = sampled(samplers.texture, *environment.map);
    vk::WriteDescriptorSet writes[] = {vkx::uniformBufferWrite(0, ubo), vkx::sampledImageWrite(1, albedo),
                                       vkx::sampledImageWrite(2, normal),
                                       // Separate bindings, not arrays: lavapipe has no dynamic
                                       // indexing of sampler arrays.
                                       vkx::sampledImageWrite(4, compare[0]), vkx::sampledImageWrite(5, compare[1]),
                                       vkx::sampledImageWrite(6, compare[2]), vkx::sampledImageWrite(7, raw[0]),
                                       vkx::sampledImageWrite(8, raw[1]), vkx::sampledImageWrite(9, raw[2]),
                                       vkx::sampledImageWrite(10, metalRough), vkx::sampledImageWrite(11, occlusion),
                                       vkx::sampledImageWrite(12, irradiance), vkx::sampledImageWrite(13, specular),
                                       vkx::sampledImageWrite(14, dfg), vkx::sampledImageWrite(15, compare[3]),
                                       vkx::sampledImageWrite(16, raw[3]), vkx::sampledImageWrite(17, map)};
    cmd.pushDescriptorSetKHR(vk::PipelineBindPoint::eGraphics, *layout_, 0, writes);
    drawMesh(draw);
  }
  cmd.endRendering();
  rec.endPass("gbuffer");
}

}  // namespace sss
