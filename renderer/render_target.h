// One client's render targets at one size (the G-buffer of Sascha Willems' `deferred` sample,
// plus the SSS, bloom and output images), its readback buffer, its command buffer, fence and
// timestamp queries. Internal to the renderer; clients see the opaque sss::RenderTarget.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "renderer.h"
#include "vk/resources.h"

namespace sss {

namespace fmt {
constexpr vk::Format kHdr = vk::Format::eR16G16B16A16Sfloat;
constexpr vk::Format kDepth = vk::Format::eD32Sfloat;
constexpr vk::Format kOutput = vk::Format::eR8G8B8A8Unorm;
}  // namespace fmt

struct RenderTarget::Impl {
  // `frame`: the target a client renders into (with its readback buffers, command buffer, fence
  // and queries); false: a comparison's side B, recorded into its frame target's command buffer.
  Impl(const vkx::Context& ctx, uint32_t width, uint32_t height, bool frame = true);

  vk::Extent2D extent;
  vk::Extent2D bloomExtent;  // a quarter of `extent` per side (bloom is a wide, soft glow)

  // A comparison's side blurs only the columns [first, last) it shows and what reads them
  // (restrictToShownColumns in renderer.cpp): those columns and what the margin around them
  // depends on. Its scene and samples are reused only for equal ones; nullopt: every column.
  struct ShownColumns {
    int32_t first = 0, last = 0;
    bool bloom = false;
    double bloomRadius = 0.0;
    bool fxaa = false;
    bool operator==(const ShownColumns&) const = default;
  };

  // G-buffer (MRT of the G-buffer pass) and its depth attachment.
  // RGBA16F: rgb albedo x diffuse irradiance; a: view-space distance along -Z signed by the
  // matte (> 0 skin, < 0 other geometry, 0 background). Depth rides in the colour's alpha so
  // that each SSS tap is one fetch and no depth or matte target is written.
  vkx::Image diffuse;
  vkx::Image specular;     // RGBA16F
  vkx::Image depth;        // D32F
  // SSS intermediate (full resolution); the passes write their result back into `diffuse`.
  vkx::Image sssA;
  // The composite's copy for the anti-aliasing pass (fxaa_pass.h): the output's sRGB-encoded
  // colour with luma in alpha, RGBA8 like the output (FXAA reads it about 9 times per pixel:
  // an 8-bit image costs lavapipe about 60 % of a half-float one).
  vkx::Image ldr;
  vkx::Image& antiAliasingSource() { return ldr; }
  // The six-Gaussian cascade's second intermediate (the reference path's sum of terms), and the
  // cascade's quarter-size images for its wide Gaussians (ping, pong, weighted sum): created when
  // either is first used.
  vkx::Image sssB;
  vkx::Image sssLowA, sssLowB, sssLowSum;
  void sixGaussianScratch(const vkx::Context& ctx);
  // Bloom ping-pong at quarter resolution.
  vkx::Image bloomA;
  vkx::Image bloomB;
  // Tone-mapped sRGB output and its host-visible copies: two, used in turn, so that a frame can
  // be encoded from one while the next frame is rendered into the other.
  vkx::Image output;
  // Progressive refinement: the running mean of a still's samples (RGBA16F, linear light,
  // tone-mapped), `accumSamples` samples of the state `accumKey`.
  vkx::Image accum;
  std::optional<RenderParams> accumKey;
  std::optional<ShownColumns> accumColumns;  // the columns its samples were blurred in
  uint32_t accumSamples = 0;
  // accumSamples is 1 and that sample is still only in `ldr` (a one-sample still is not
  // accumulated until a second sample of its state is asked for).
  bool firstSampleInLdr = false;
  std::array<vkx::Buffer, 2> readback;
  uint32_t nextReadback = 0;
  vkx::Buffer frameUniforms;  // gpu::FrameUniforms, host-visible
  vkx::Buffer kernel;         // gpu::SeparableKernel, host-visible
  // The SSS parameters `kernel` was computed for: it is recomputed only when they change.
  std::optional<SssParams> kernelParams;
  float kernelReachMm = 0.0f;  // the kernel's largest |offset|
  // One shadow map per light slot, created when a light first casts a shadow and re-created
  // when the requested size changes.
  std::array<vkx::Image, 3> shadowMaps;
  vkx::Image& shadowMap(const vkx::Context& ctx, size_t light, uint32_t size);

  // What the images hold, to skip work whose inputs did not change. Set only once a frame has
  // completed, cleared before recording work that overwrites them.
  struct ShadowKey {
    glm::mat4 viewProj;
    bool sphere = false, teapot = false;
    uint32_t size = 0;
    uint64_t model = 0;  // GpuModel::serial of the casters (0: the built-in head)
    double modelScale = 1.0;
    bool operator==(const ShadowKey&) const = default;
  };
  std::array<std::optional<ShadowKey>, 3> shadowKeys;
  // The parameters (less post-processing: sceneKeyOf in renderer.cpp) and the sample (its
  // jitter) that the G-buffer and the SSS result in `diffuse` were rendered with.
  std::optional<RenderParams> sceneKey;
  uint32_t sceneSample = 0;
  std::optional<ShownColumns> sceneColumns;  // the columns `diffuse` is blurred in (nullopt: all)

  // A comparison's side B (passes/compare_pass.h): its own G-buffer, SSS, bloom, accumulation
  // and output images at this size, created by the first frame with `compare.enabled` and
  // released by the first frame without it. Counted in memoryBytes().
  std::unique_ptr<Impl> compareB;

  vk::raii::CommandPool pool{nullptr};
  vk::raii::CommandBuffer cmd{nullptr};
  vk::raii::Fence fence{nullptr};
  vk::raii::QueryPool queries{nullptr};
  static constexpr uint32_t kMaxTimestamps = 64;  // both sides of a comparison

  uint64_t memoryBytes() const;
};

}  // namespace sss
