// Headless readback (see readback_pass.h).
#include "passes/readback_pass.h"

namespace sss {

void recordReadback(FrameRecorder& rec, RenderTarget::Impl& t, const vkx::Buffer& dst) {
  const auto& cmd = rec.cmd();
  t.output.transition(cmd, vk::ImageLayout::eTransferSrcOptimal);
  vk::BufferImageCopy region{
      .bufferOffset = 0,
      .bufferRowLength = 0,  // tightly packed
      .bufferImageHeight = 0,
      .imageSubresource = {.aspectMask = vk::ImageAspectFlagBits::eColor, .mipLevel = 0, .baseArrayLayer = 0, .layerCount = 1},
      .imageExtent = {t.extent.width, t.extent.height, 1}};
  cmd.copyImageToBuffer(*t.output.image, vk::ImageLayout::eTransferSrcOptimal, *dst.buffer, region);
  vk::BufferMemoryBarrier2 toHost{.srcStageMask = vk::PipelineStageFlagBits2::eCopy,
                                  .srcAccessMask = vk::AccessFlagBits2::eTransferWrite,
                                  .dstStageMask = vk::PipelineStageFlagBits2::eHost,
                                  .dstAccessMask = vk::AccessFlagBits2::eHostRead,
                                  .srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
                                  .dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
                                  .buffer = *dst.buffer,
                                  .offset = 0,
                                  .size = VK_WHOLE_SIZE};
  cmd.pipelineBarrier2(vk::DependencyInfo{.bufferMemoryBarrierCount = 1, .pBufferMemoryBarriers = &toHost});
  rec.endPass("readback");
}

}  // namespace sss
