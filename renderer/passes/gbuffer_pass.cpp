// G-buffer pass (see gbuffer_pass.h).
#include "passes/gbuffer_pass.h"

#include "scene/mesh.h"
#include "vk/pipelines.h"

namespace sss {
namespace {

const vkx::Binding kBindings[] = {{0, vk::DescriptorType::eUniformBuffer},
                                  {1, vk::DescriptorType::eCombinedImageSampler}};

vk::raii::Pipeline makePipeline(const vk::raii::Device& device, const vk::raii::PipelineLayout& layout) {
  using A = vk::VertexInputAttributeDescription;
  return vkx::PipelineBuilder(device, "gbuffer.vert", "gbuffer.frag")
      .vertexInput({{.binding = 0, .stride = sizeof(Vertex), .inputRate = vk::VertexInputRate::eVertex}},
                   {A{.location = 0, .binding = 0, .format = vk::Format::eR32G32B32Sfloat, .offset = offsetof(Vertex, position)},
                    A{.location = 1, .binding = 0, .format = vk::Format::eR32G32B32Sfloat, .offset = offsetof(Vertex, normal)},
                    A{.location = 2, .binding = 0, .format = vk::Format::eR32G32Sfloat, .offset = offsetof(Vertex, uv)},
                    A{.location = 3, .binding = 0, .format = vk::Format::eR32G32B32A32Sfloat, .offset = offsetof(Vertex, tangent)}})
      .colorFormats({fmt::kHdr, fmt::kHdr, fmt::kLinearDepth, fmt::kMatte})
      .depthFormat(fmt::kDepth)
      .build(layout);
}

}  // namespace

GBufferPass::GBufferPass(const vkx::Context& ctx)
    : setLayout_(vkx::makePushDescriptorLayout(ctx.device(), kBindings)),
      layout_(vkx::makePipelineLayout(ctx.device(), setLayout_, sizeof(gpu::ObjectConstants))),
      pipeline_(makePipeline(ctx.device(), layout_)) {}

void GBufferPass::record(FrameRecorder& rec, RenderTarget::Impl& t, const Samplers& samplers,
                         std::span<const Draw> draws, glm::vec3 bg) const {
  const auto& cmd = rec.cmd();
  using L = ColorAttachment::Load;
  beginRendering(cmd,
                 {{&t.diffuse, L::Clear, {std::array<float, 4>{bg.r, bg.g, bg.b, 1.0f}}},
                  {&t.specular, L::Clear, {std::array<float, 4>{0, 0, 0, 1}}},
                  {&t.linearDepth, L::Clear, {std::array<float, 4>{0, 0, 0, 0}}},
                  {&t.matte, L::Clear, {std::array<float, 4>{0, 0, 0, 0}}}},
                 &t.depth);
  cmd.bindPipeline(vk::PipelineBindPoint::eGraphics, *pipeline_);
  vk::DescriptorBufferInfo ubo{.buffer = *t.frameUniforms.buffer, .offset = 0, .range = VK_WHOLE_SIZE};
  for (const auto& draw : draws) {
    vk::DescriptorImageInfo albedo = sampled(samplers.texture, *draw.albedo);
    vk::WriteDescriptorSet writes[] = {vkx::uniformBufferWrite(0, ubo), vkx::sampledImageWrite(1, albedo)};
    cmd.pushDescriptorSetKHR(vk::PipelineBindPoint::eGraphics, *layout_, 0, writes);
    cmd.pushConstants<gpu::ObjectConstants>(*layout_, vk::ShaderStageFlagBits::eVertex | vk::ShaderStageFlagBits::eFragment,
                                            0, draw.constants);
    cmd.bindVertexBuffers(0, {*draw.mesh->vertices.buffer}, {vk::DeviceSize(0)});
    cmd.bindIndexBuffer(*draw.mesh->indices.buffer, 0, vk::IndexType::eUint32);
    cmd.drawIndexed(draw.mesh->indexCount, 1, 0, 0, 0);
  }
  cmd.endRendering();
  rec.endPass("gbuffer");
}

}  // namespace sss
