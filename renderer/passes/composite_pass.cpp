// Composite (see composite_pass.h).
#include "passes/composite_pass.h"

#include "gpu_types.h"
#include "vk/pipelines.h"

namespace sss {
namespace {

const vkx::Binding kBindings[] = {{0, vk::DescriptorType::eCombinedImageSampler},
                                  {1, vk::DescriptorType::eCombinedImageSampler},
                                  {2, vk::DescriptorType::eCombinedImageSampler}};

// Depth view: d / (d + 0.5 m), so the head (about 0.4 m away) is mid-grey and farther is brighter.
constexpr float kDepthViewScale = 0.5f;

vk::raii::Pipeline makePipeline(const vk::raii::Device& device, const vk::raii::PipelineLayout& layout, int view) {
  vkx::SpecConstants spec;
  spec.add(int32_t(view));
  return vkx::PipelineBuilder(device, "fullscreen.vert", "composite.frag")
      .fragmentSpec(spec)
      .colorFormats({fmt::kOutput, fmt::kOutput})
      .build(layout);
}

}  // namespace

CompositePass::CompositePass(const vkx::Context& ctx)
    : setLayout_(vkx::makePushDescriptorLayout(ctx.device(), kBindings)),
      layout_(vkx::makePipelineLayout(ctx.device(), setLayout_, sizeof(gpu::CompositePush))),
      pipelines_{makePipeline(ctx.device(), layout_, 0), makePipeline(ctx.device(), layout_, 1),
                 makePipeline(ctx.device(), layout_, 2), makePipeline(ctx.device(), layout_, 3),
                 makePipeline(ctx.device(), layout_, 4), makePipeline(ctx.device(), layout_, 5)} {}

void CompositePass::record(FrameRecorder& rec, RenderTarget::Impl& t, const Samplers& s, vkx::Image& diffuse,
                           vkx::Image& bloom, DebugView view, float bloomIntensity, const PostParams& post,
                           std::optional<vk::Rect2D> area) const {
  const auto& cmd = rec.cmd();
  readAsTextures(cmd, {&diffuse, &t.specular, &bloom});
  beginRendering(cmd, {{&t.output}, {&t.antiAliasingSource()}}, nullptr, DepthLoad::Clear, area);
  cmd.bindPipeline(vk::PipelineBindPoint::eGraphics, *pipelines_.at(static_cast<size_t>(view)));
  vk::DescriptorImageInfo d = sampled(s.nearestClamp, diffuse), sp = sampled(s.nearestClamp, t.specular),
                          b = sampled(s.linearClamp, bloom);
  vk::WriteDescriptorSet writes[] = {vkx::sampledImageWrite(0, d), vkx::sampledImageWrite(1, sp),
                                     vkx::sampledImageWrite(2, b)};
  cmd.pushDescriptorSetKHR(vk::PipelineBindPoint::eGraphics, *layout_, 0, writes);
  cmd.pushConstants<gpu::CompositePush>(*layout_, vk::ShaderStageFlagBits::eVertex | vk::ShaderStageFlagBits::eFragment,
                                        0, gpu::CompositePush{bloomIntensity, kDepthViewScale, float(post.exposure),
                                                           post.tonemap == Tonemap::Filmic ? 1 : 0});
  drawFullscreenTriangle(cmd);
  cmd.endRendering();
  rec.endPass("composite");
}

}  // namespace sss
