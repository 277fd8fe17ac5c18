// Six-Gaussian SSS (see sss_six_gaussian_pass.h).
#include "passes/sss_six_gaussian_pass.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "gpu_types.h"
#include "sss_kernel.h"
#include "vk/pipelines.h"

namespace sss {
namespace {

// Taps per side over +-3 sigma: 9 taps (0.75 sigma apart) keep the wide steps smooth with
// bilinear taps; the two narrowest increments (sigma 0.08 and 0.21 profile mm, a pixel or
// two at typical distances) need only 5, which saves a third of those four passes.
constexpr int kHalfTaps[] = {2, 4};
constexpr float kNarrowSigmaMm = 0.25f;

const vkx::Binding kBindings[] = {{0, vk::DescriptorType::eCombinedImageSampler}};

vk::raii::Pipeline makePipeline(const vk::raii::Device& device, const vk::raii::PipelineLayout& layout,
                                int halfTaps, bool accumulate, bool follow) {
  vkx::SpecConstants spec;
  spec.add(int32_t(halfTaps)).add(int32_t(accumulate ? 1 : 0)).add(int32_t(follow ? 1 : 0));
  vkx::PipelineBuilder builder(device, "fullscreen.vert", "sss_gaussian.frag");
  builder.fragmentSpec(spec);
  if (accumulate) {
    builder.colorFormats({fmt::kHdr, fmt::kHdr}).additiveBlend(1);
  } else {
    builder.colorFormats({fmt::kHdr});
  }
  return builder.build(layout);
}

}  // namespace

SssSixGaussianPass::SssSixGaussianPass(const vkx::Context& ctx)
    : setLayout_(vkx::makePushDescriptorLayout(ctx.device(), kBindings)),
      layout_(vkx::makePipelineLayout(ctx.device(), setLayout_, sizeof(gpu::GaussianPush))) {
  for (int taps = 0; taps < 2; ++taps)
    for (int follow = 0; follow < 2; ++follow) {
      horizontal_[taps][follow] = makePipeline(ctx.device(), layout_, kHalfTaps[taps], false, follow == 1);
      verticalAccumulate_[taps][follow] = makePipeline(ctx.device(), layout_, kHalfTaps[taps], true, follow == 1);
    }
}

float SssSixGaussianPass::passReachMm() {
  float reach = 0.0f, previous = 0.0f;
  for (const GaussianTerm& g : sixGaussianProfile()) {
    reach = std::max(reach, 3.0f * std::sqrt(std::max(g.variance - previous, 0.0f)));
    previous = g.variance;
  }
  return reach;
}

void SssSixGaussianPass::record(FrameRecorder& rec, RenderTarget::Impl& t, const Samplers& s, glm::vec2 uvPerMm,
                                float rejectPerMetre, const PixelRect& rect) const {
  const int follow = rejectPerMetre > 0.0f ? 1 : 0;
  const vk::Rect2D area{{rect.x, rect.y}, {rect.width, rect.height}};
  if (!*t.sssB.image) throw std::logic_error("six-Gaussian SSS needs the target's sssB (RenderTarget::Impl::sixGaussianScratch)");
  vkx::Image& scratch = t.sssB;
  const auto& cmd = rec.cmd();
  using L = ColorAttachment::Load;
  const auto stages = vk::ShaderStageFlagBits::eVertex | vk::ShaderStageFlagBits::eFragment;
  vkx::Image* src = &t.diffuse;
  float previousVariance = 0.0f;
  int step = 0;
  const auto& profile = sixGaussianProfile();
  for (const GaussianTerm& g : profile) {
    float sigma = std::sqrt(std::max(g.variance - previousVariance, 0.0f));
    const int taps = sigma < kNarrowSigmaMm ? 0 : 1;
    previousVariance = g.variance;
    gpu::GaussianPush push{.uvPerMmAtUnitDepth = {uvPerMm.x, 0.0f}, .sigmaMm = sigma,
                           .lastStep = step + 1 == int(profile.size()) ? 1.0f : 0.0f,
                           .weight = glm::vec4(g.weight, 0.0f),
                           .rejectPerMetre = rejectPerMetre,
                           .firstStep = step == 0 ? 1.0f : 0.0f};
    auto bind = [&](vkx::Image& input) {
      vk::DescriptorImageInfo color = sampled(s.linearClamp, input);
      vk::WriteDescriptorSet writes[] = {vkx::sampledImageWrite(0, color)};
      cmd.pushDescriptorSetKHR(vk::PipelineBindPoint::eGraphics, *layout_, 0, writes);
      cmd.pushConstants<gpu::GaussianPush>(*layout_, stages, 0, push);
    };

    // Horizontal: src -> sssA.
    readAsTextures(cmd, {src});
    beginRendering(cmd, {{&t.sssA, L::Keep}}, nullptr, DepthLoad::Clear, area);
    cmd.bindPipeline(vk::PipelineBindPoint::eGraphics, *horizontal_[taps][follow]);
    bind(*src);
    drawFullscreenTriangle(cmd);
    cmd.endRendering();
    rec.endPass("sss_g" + std::to_string(step) + "_h");

    // Vertical: sssA -> scratch, and accumulate weight * result into diffuse (the first step
    // clears it within `rect`, after the first horizontal pass has read it).
    push.uvPerMmAtUnitDepth = {0.0f, uvPerMm.y};
    readAsTextures(cmd, {&t.sssA});
    beginRendering(cmd, {{&scratch, L::Keep}, {&t.diffuse, step == 0 ? L::Clear : L::Keep, {std::array<float, 4>{0, 0, 0, 0}}}},
                   nullptr, DepthLoad::Clear, area);
    cmd.bindPipeline(vk::PipelineBindPoint::eGraphics, *verticalAccumulate_[taps][follow]);
    bind(t.sssA);
    drawFullscreenTriangle(cmd);
    cmd.endRendering();
    rec.endPass("sss_g" + std::to_string(step) + "_v");
    src = &scratch;
    ++step;
  }
}

}  // namespace sss
