// Separable SSS (see sss_separable_pass.h).
#include "passes/sss_separable_pass.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "gpu_types.h"
#include "vk/pipelines.h"

namespace sss {
namespace {

const vkx::Binding kBindings[] = {{0, vk::DescriptorType::eCombinedImageSampler},
                                  {3, vk::DescriptorType::eUniformBuffer}};

}  // namespace

SssSeparablePass::SssSeparablePass(const vkx::Context& ctx)
    : setLayout_(vkx::makePushDescriptorLayout(ctx.device(), kBindings)),
      layout_(vkx::makePipelineLayout(ctx.device(), setLayout_, sizeof(gpu::SeparablePush))) {
  for (size_t i = 0; i < std::size(kTapCounts); ++i)
    for (int follow = 0; follow < 2; ++follow) {
      vkx::SpecConstants spec;
      spec.add(int32_t(kTapCounts[i])).add(int32_t(follow));
      pipelines_[i][follow] = vkx::PipelineBuilder(ctx.device(), "fullscreen.vert", "sss_separable.frag")
                                  .fragmentSpec(spec)
                                  .colorFormats({fmt::kHdr})
                                  .geometryMask(fmt::kDepth)
                                  .build(layout_);
    }
}

void SssSeparablePass::blur(FrameRecorder& rec, RenderTarget::Impl& t, const Samplers& s, vkx::Image& src,
                            vkx::Image& dst, ColorAttachment::Load dstLoad, vkx::Image& geometryDepth,
                            const gpu::SeparablePush& push, const vk::raii::Pipeline& pipeline,
                            const PixelRect& rect, const char* name) const {
  const auto& cmd = rec.cmd();
  readAsTextures(cmd, {&src});
  // Only pixels with geometry are shaded (drawFullscreenTriangleOnGeometry). The others must
  // hold what the G-buffer wrote there: diffuse keeps it (Keep), and sssA, which the vertical
  // pass reads within `rect`, gets the G-buffer's clear value there (Clear). Outside `rect`
  // diffuse is as the G-buffer wrote it and sssA is never read.
  beginRendering(cmd, {{&dst, dstLoad, diffuseClearValue(kBackgroundColor)}}, &geometryDepth, DepthLoad::Keep,
                 vk::Rect2D{{rect.x, rect.y}, {rect.width, rect.height}});
  cmd.bindPipeline(vk::PipelineBindPoint::eGraphics, *pipeline);
  vk::DescriptorImageInfo color = sampled(s.nearestClamp, src);
  vk::DescriptorBufferInfo kernel{.buffer = *t.kernel.buffer, .offset = 0, .range = VK_WHOLE_SIZE};
  vk::WriteDescriptorSet writes[] = {vkx::sampledImageWrite(0, color), vkx::uniformBufferWrite(3, kernel)};
  cmd.pushDescriptorSetKHR(vk::PipelineBindPoint::eGraphics, *layout_, 0, writes);
  cmd.pushConstants<gpu::SeparablePush>(*layout_, vk::ShaderStageFlagBits::eVertex | vk::ShaderStageFlagBits::eFragment,
                                        0, push);
  drawFullscreenTriangleOnGeometry(cmd, dst.extent);
  cmd.endRendering();
  rec.endPass(name);
}

void SssSeparablePass::record(FrameRecorder& rec, RenderTarget::Impl& t, vkx::Image& geometryDepth, const Samplers& s,
                              glm::vec2 uvPerMm, int taps, float rejectPerMetre, const PixelRect& rect,
                              glm::vec2 tapShift) const {
  size_t variant = std::find(std::begin(kTapCounts), std::end(kTapCounts), taps) - std::begin(kTapCounts);
  if (variant == std::size(kTapCounts)) throw std::invalid_argument("unsupported SSS kernel size " + std::to_string(taps));
  const auto& pipeline = pipelines_[variant][rejectPerMetre > 0.0f ? 1 : 0];
  const glm::vec2 pxPerMm = uvPerMm * glm::vec2(t.extent.width, t.extent.height);
  blur(rec, t, s, t.diffuse, t.sssA, ColorAttachment::Load::Clear, geometryDepth, {{pxPerMm.x, 0.0f}, rejectPerMetre, tapShift.x},
       pipeline, rect, "sss_h");
  // The vertical pass writes straight back into diffuse: no copy, and bloom and composite read
  // one image whatever the SSS mode.
  blur(rec, t, s, t.sssA, t.diffuse, ColorAttachment::Load::Keep, geometryDepth, {{0.0f, pxPerMm.y}, rejectPerMetre, tapShift.y},
       pipeline, rect, "sss_v");
}

}  // namespace sss
