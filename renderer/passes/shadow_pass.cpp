// Shadow maps (see shadow_pass.h).
#include "passes/shadow_pass.h"

#include "gpu_types.h"
#include "render_target.h"
#include "scene/mesh.h"
#include "vk/pipelines.h"

namespace sss {

namespace {
const vkx::Binding kMaskBindings[] = {{0, vk::DescriptorType::eCombinedImageSampler}};
}  // namespace

ShadowPass::ShadowPass(const vkx::Context& ctx)
    : device_(ctx.device()),
      layout_(vkx::makePipelineLayout(ctx.device(), sizeof(gpu::ShadowPush))),
      pipeline_(vkx::PipelineBuilder(ctx.device(), "shadow.vert", "")
                    .vertexInput({{.binding = 0, .stride = sizeof(Vertex), .inputRate = vk::VertexInputRate::eVertex}},
                                 {{.location = 0, .binding = 0, .format = vk::Format::eR32G32B32Sfloat,
                                   .offset = offsetof(Vertex, position)}})
                    .colorFormats({})
                    .depthFormat(fmt::kDepth)
                    // Slope-scaled bias against acne on surfaces grazing the light; the G-buffer
                    // adds a small normal offset too.
                    .depthBias(1.25f, 1.75f)
                    .build(layout_)),
      maskSetLayout_(vkx::makePushDescriptorLayout(ctx.device(), kMaskBindings)),
      maskLayout_(vkx::makePipelineLayout(ctx.device(), maskSetLayout_, sizeof(gpu::ShadowMaskPush))) {}

void ShadowPass::record(FrameRecorder& rec, vkx::Image& map, const glm::mat4& viewProj,
                        std::span<const Caster> casters, std::string name, vk::Sampler textureSampler) {
  const auto& cmd = rec.cmd();
  beginDepthRendering(cmd, map);
  cmd.bindPipeline(vk::PipelineBindPoint::eGraphics, *pipeline_);
  bool anyMasked = false;
  for (const auto& caster : casters) {
    if (caster.coverage) {
      anyMasked = true;
      continue;
    }
    cmd.pushConstants<gpu::ShadowPush>(*layout_, vk::ShaderStageFlagBits::eVertex | vk::ShaderStageFlagBits::eFragment,
                                       0, gpu::ShadowPush{viewProj * caster.model});
    cmd.bindVertexBuffers(0, {*caster.mesh->vertices.buffer}, {vk::DeviceSize(0)});
    cmd.bindIndexBuffer(*caster.mesh->indices.buffer, 0, vk::IndexType::eUint32);
    cmd.drawIndexed(caster.mesh->indexCount, 1, 0, 0, 0);
  }
  if (anyMasked) {
    if (!*maskPipeline_) {
      using A = vk::VertexInputAttributeDescription;
      maskPipeline_ =
          vkx::PipelineBuilder(device_, "shadow_mask.vert", "shadow_mask.frag")
              .vertexInput({{.binding = 0, .stride = sizeof(Vertex), .inputRate = vk::VertexInputRate::eVertex}},
                           {A{.location = 0, .binding = 0, .format = vk::Format::eR32G32B32Sfloat,
                              .offset = offsetof(Vertex, position)},
                            A{.location = 2, .binding = 0, .format = vk::Format::eR32G32Sfloat, .offset = offsetof(Vertex, uv)}})
              .colorFormats({})
              .depthFormat(fmt::kDepth)
              .depthBias(1.25f, 1.75f)
              .build(maskLayout_);
    }
    cmd.bindPipeline(vk::PipelineBindPoint::eGraphics, *maskPipeline_);
    for (const auto& caster : casters) {
      if (!caster.coverage) continue;
      vk::DescriptorImageInfo coverage = sampled(textureSampler, *caster.coverage);
      vk::WriteDescriptorSet writes[] = {vkx::sampledImageWrite(0, coverage)};
      cmd.pushDescriptorSetKHR(vk::PipelineBindPoint::eGraphics, *maskLayout_, 0, writes);
      cmd.pushConstants<gpu::ShadowMaskPush>(
          *maskLayout_, vk::ShaderStageFlagBits::eVertex | vk::ShaderStageFlagBits::eFragment, 0,
          gpu::ShadowMaskPush{viewProj * caster.model, glm::vec4(caster.cutoff, caster.alphaFactor, 0.0f, 0.0f)});
      cmd.bindVertexBuffers(0, {*caster.mesh->vertices.buffer}, {vk::DeviceSize(0)});
      cmd.bindIndexBuffer(*caster.mesh->indices.buffer, 0, vk::IndexType::eUint32);
      cmd.drawIndexed(caster.mesh->indexCount, 1, 0, 0, 0);
    }
  }
  cmd.endRendering();
  rec.endPass(std::move(name));
}

}  // namespace sss
