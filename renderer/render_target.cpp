// One client's render targets (see render_target.h).
#include "render_target.h"

#include "gpu_types.h"

namespace sss {
namespace {

using U = vk::ImageUsageFlagBits;
constexpr vk::ImageUsageFlags kColorTarget = U::eColorAttachment | U::eSampled;
// The G-buffer's colour images are also copied from side A into a comparison's side B.
constexpr vk::ImageUsageFlags kGBufferColor = kColorTarget | U::eTransferSrc | U::eTransferDst;

}  // namespace

RenderTarget::Impl::Impl(const vkx::Context& ctx, uint32_t width, uint32_t height, bool frame)
    : extent{width, height}, bloomExtent{std::max(1u, (width + 3) / 4), std::max(1u, (height + 3) / 4)} {
  diffuse = vkx::createImage(ctx, {extent, fmt::kHdr, kGBufferColor, 1, vk::ImageAspectFlagBits::eColor, "diffuse"});
  specular = vkx::createImage(ctx, {extent, fmt::kHdr, kGBufferColor, 1, vk::ImageAspectFlagBits::eColor, "specular"});
  depth = vkx::createImage(ctx, {extent, fmt::kDepth, U::eDepthStencilAttachment, 1, vk::ImageAspectFlagBits::eDepth, "depth"});
  sssA = vkx::createImage(ctx, {extent, fmt::kHdr, kColorTarget, 1, vk::ImageAspectFlagBits::eColor, "sss_a"});
  bloomA = vkx::createImage(ctx, {bloomExtent, fmt::kHdr, kColorTarget, 1, vk::ImageAspectFlagBits::eColor, "bloom_a"});
  bloomB = vkx::createImage(ctx, {bloomExtent, fmt::kHdr, kColorTarget, 1, vk::ImageAspectFlagBits::eColor, "bloom_b"});
  output = vkx::createImage(ctx, {extent, fmt::kOutput, U::eColorAttachment | U::eTransferSrc | U::eTransferDst | U::eSampled, 1,
                                  vk::ImageAspectFlagBits::eColor, "output"});
  accum = vkx::createImage(ctx, {extent, fmt::kHdr, kColorTarget, 1, vk::ImageAspectFlagBits::eColor, "accum"});
  ldr = vkx::createImage(ctx, {extent, fmt::kOutput, kColorTarget, 1, vk::ImageAspectFlagBits::eColor, "ldr"});
  frameUniforms = vkx::createBuffer(ctx, sizeof(gpu::FrameUniforms), vk::BufferUsageFlagBits::eUniformBuffer, true);
  kernel = vkx::createBuffer(ctx, sizeof(gpu::SeparableKernel), vk::BufferUsageFlagBits::eUniformBuffer, true);
  if (!frame) return;
  for (auto& buffer : readback)
    buffer = vkx::createBuffer(ctx, vk::DeviceSize(width) * height * 4, vk::BufferUsageFlagBits::eTransferDst, true);

  pool = vk::raii::CommandPool(ctx.device(), vk::CommandPoolCreateInfo{
                                                 .flags = vk::CommandPoolCreateFlagBits::eResetCommandBuffer,
                                                 .queueFamilyIndex = ctx.queueFamily()});
  cmd = std::move(vk::raii::CommandBuffers(ctx.device(), {.commandPool = *pool,
                                                          .level = vk::CommandBufferLevel::ePrimary,
                                                          .commandBufferCount = 1})[0]);
  fence = vk::raii::Fence(ctx.device(), vk::FenceCreateInfo{});
  queries = vk::raii::QueryPool(ctx.device(), vk::QueryPoolCreateInfo{.queryType = vk::QueryType::eTimestamp,
                                                                      .queryCount = kMaxTimestamps});
}

void RenderTarget::Impl::sixGaussianScratch(const vkx::Context& ctx) {
  if (!*sssB.image)
    sssB = vkx::createImage(ctx, {extent, fmt::kHdr, kColorTarget, 1, vk::ImageAspectFlagBits::eColor, "sss_b"});
  if (!*sssLowA.image) {
    const vk::Extent2D quarter{(extent.width + 3) / 4, (extent.height + 3) / 4};
    sssLowA = vkx::createImage(ctx, {quarter, fmt::kHdr, kColorTarget, 1, vk::ImageAspectFlagBits::eColor, "sss_low_a"});
    sssLowB = vkx::createImage(ctx, {quarter, fmt::kHdr, kColorTarget, 1, vk::ImageAspectFlagBits::eColor, "sss_low_b"});
    sssLowSum = vkx::createImage(ctx, {quarter, fmt::kHdr, kColorTarget, 1, vk::ImageAspectFlagBits::eColor, "sss_low_sum"});
  }
}

vkx::Image& RenderTarget::Impl::shadowMap(const vkx::Context& ctx, size_t light, uint32_t size) {
  vkx::Image& map = shadowMaps.at(light);
  if (!*map.image || map.extent.width != size)
    map = vkx::createImage(ctx, {{size, size}, fmt::kDepth, U::eDepthStencilAttachment | U::eSampled, 1,
                                 vk::ImageAspectFlagBits::eDepth, "shadow_map"});
  return map;
}

uint64_t RenderTarget::Impl::memoryBytes() const {
  uint64_t total = 0;
  for (const vkx::Image* img : {&diffuse, &specular, &depth, &sssA, &sssB, &sssLowA, &sssLowB, &sssLowSum,
                                &bloomA, &bloomB, &output, &accum, &ldr})
    total += img->bytes;
  for (const vkx::Image& map : shadowMaps) total += map.bytes;
  for (const vkx::Buffer* buf : {&readback[0], &readback[1], &frameUniforms, &kernel}) total += buf->bytes;
  if (compareB) total += compareB->memoryBytes();
  return total;
}

RenderTarget::RenderTarget(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RenderTarget::~RenderTarget() = default;
uint32_t RenderTarget::width() const { return impl_->extent.width; }
uint32_t RenderTarget::height() const { return impl_->extent.height; }
uint64_t RenderTarget::deviceMemoryBytes() const { return impl_->memoryBytes(); }

}  // namespace sss
