// Shadow maps (see shadow_pass.h).
#include "passes/shadow_pass.h"

#include "gpu_types.h"
#include "render_target.h"
#include "scene/mesh.h"
#include "vk/pipelines.h"

namespace sss {

ShadowPass::ShadowPass(const vkx::Context& ctx)
    : layout_(vkx::makePipelineLayout(ctx.device(), sizeof(gpu::ShadowPush))),
      pipeline_(vkx::PipelineBuilder(ctx.device(), "shadow.vert", "")
                    .vertexInput({{.binding = 0, .stride = sizeof(Vertex), .inputRate = vk::VertexInputRate::eVertex}},
                                 {{.location = 0, .binding = 0, .format = vk::Format::eR32G32B32Sfloat,
                                   .offset = offsetof(Vertex, position)}})
                    .colorFormats({})
                    .depthFormat(fmt::kDepth)
                    // Slope-scaled bias against acne on surfaces grazing the light; the G-buffer
                    // adds a small normal offset too.
                    .depthBias(1.25f, 1.75f)
                    .build(layout_)) {}

void ShadowPass::record(FrameRecorder& rec, vkx::Image& map, const glm::mat4& viewProj,
                        std::span<const Caster> casters, std::string name) const {
  const auto& cmd = rec.cmd();
  beginDepthRendering(cmd, map);
  cmd.bindPipeline(vk::PipelineBindPoint::eGraphics, *pipeline_);
  for (const auto& caster : casters) {
    cmd.pushConstants<gpu::ShadowPush>(*layout_, vk::ShaderStageFlagBits::eVertex | vk::ShaderStageFlagBits::eFragment,
                                       0, gpu::ShadowPush{viewProj * caster.model});
    cmd.bindVertexBuffers(0, {*caster.mesh->vertices.buffer}, {vk::DeviceSize(0)});
    cmd.bindIndexBuffer(*caster.mesh->indices.buffer, 0, vk::IndexType::eUint32);
    cmd.drawIndexed(caster.mesh->indexCount, 1, 0, 0, 0);
  }
  cmd.endRendering();
  rec.endPass(std::move(name));
}

}  // namespace sss
