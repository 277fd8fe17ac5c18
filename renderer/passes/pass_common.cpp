// Recording helpers shared by the passes (see pass_common.h).
#include "passes/pass_common.h"

#include <stdexcept>

namespace sss {

FrameRecorder::FrameRecorder(const vk::raii::CommandBuffer& cmd, vk::QueryPool queries, uint32_t maxTimestamps,
                             std::function<void(const std::string&)> afterPass)
    : cmd_(cmd), queries_(queries), maxTimestamps_(maxTimestamps), afterPass_(std::move(afterPass)) {
  cmd_.resetQueryPool(queries_, 0, maxTimestamps_);
  cmd_.writeTimestamp2(vk::PipelineStageFlagBits2::eAllCommands, queries_, 0);
}

void FrameRecorder::endPass(std::string name) {
  if (names_.size() + 1 >= maxTimestamps_) throw std::logic_error("too many passes for the timestamp pool");
  names_.push_back(prefix_ + name);
  cmd_.writeTimestamp2(vk::PipelineStageFlagBits2::eAllCommands, queries_, static_cast<uint32_t>(names_.size()));
  if (afterPass_) afterPass_(names_.back());
}

void beginRendering(const vk::raii::CommandBuffer& cmd, std::initializer_list<ColorAttachment> colors,
                    vkx::Image* depth, DepthLoad depthLoad, std::optional<vk::Rect2D> area) {
  std::vector<vk::RenderingAttachmentInfo> infos;
  vk::Extent2D extent = colors.begin()->image->extent;
  for (const auto& c : colors) {
    bool keep = c.load == ColorAttachment::Load::Keep;
    // A partial render area leaves the rest of the image as it was: never discard it then.
    c.image->transition(cmd, vk::ImageLayout::eColorAttachmentOptimal, !keep && !area);
    vk::AttachmentLoadOp op = c.load == ColorAttachment::Load::Clear ? vk::AttachmentLoadOp::eClear
                              : keep                                 ? vk::AttachmentLoadOp::eLoad
                                                                     : vk::AttachmentLoadOp::eDontCare;
    infos.push_back({.imageView = *c.image->view,
                     .imageLayout = vk::ImageLayout::eColorAttachmentOptimal,
                     .loadOp = op,
                     .storeOp = vk::AttachmentStoreOp::eStore,
                     .clearValue = vk::ClearValue{.color = c.clear}});
  }
  vk::RenderingAttachmentInfo depthInfo;
  if (depth) {
    bool keep = depthLoad == DepthLoad::Keep;
    depth->transition(cmd, vk::ImageLayout::eDepthAttachmentOptimal, !keep);
    depthInfo = {.imageView = *depth->view,
                 .imageLayout = vk::ImageLayout::eDepthAttachmentOptimal,
                 .loadOp = keep ? vk::AttachmentLoadOp::eLoad : vk::AttachmentLoadOp::eClear,
                 .storeOp = keep ? vk::AttachmentStoreOp::eStore : vk::AttachmentStoreOp::eDontCare,
                 .clearValue = vk::ClearValue{.depthStencil = {1.0f, 0}}};
  }
  const vk::Rect2D rect = area.value_or(vk::Rect2D{{0, 0}, extent});
  cmd.beginRendering(vk::RenderingInfo{.renderArea = rect,
                                       .layerCount = 1,
                                       .colorAttachmentCount = static_cast<uint32_t>(infos.size()),
                                       .pColorAttachments = infos.data(),
                                       .pDepthAttachment = depth ? &depthInfo : nullptr});
  cmd.setViewport(0, vk::Viewport{0.0f, 0.0f, float(extent.width), float(extent.height), 0.0f, 1.0f});
  cmd.setScissor(0, rect);
}

void beginDepthRendering(const vk::raii::CommandBuffer& cmd, vkx::Image& depth) {
  depth.transition(cmd, vk::ImageLayout::eDepthAttachmentOptimal, true);
  vk::RenderingAttachmentInfo info{.imageView = *depth.view,
                                   .imageLayout = vk::ImageLayout::eDepthAttachmentOptimal,
                                   .loadOp = vk::AttachmentLoadOp::eClear,
                                   .storeOp = vk::AttachmentStoreOp::eStore,
                                   .clearValue = vk::ClearValue{.depthStencil = {1.0f, 0}}};
  cmd.beginRendering(vk::RenderingInfo{.renderArea = {{0, 0}, depth.extent}, .layerCount = 1, .pDepthAttachment = &info});
  cmd.setViewport(0, vk::Viewport{0.0f, 0.0f, float(depth.extent.width), float(depth.extent.height), 0.0f, 1.0f});
  cmd.setScissor(0, vk::Rect2D{{0, 0}, depth.extent});
}

void readAsTextures(const vk::raii::CommandBuffer& cmd, std::initializer_list<vkx::Image*> images) {
  for (auto* img : images)
    if (img->layout != vk::ImageLayout::eShaderReadOnlyOptimal) img->transition(cmd, vk::ImageLayout::eShaderReadOnlyOptimal);
}

void drawFullscreenTriangle(const vk::raii::CommandBuffer& cmd) { cmd.draw(3, 1, 0, 0); }

void drawFullscreenTriangleOnGeometry(const vk::raii::CommandBuffer& cmd, vk::Extent2D extent) {
  cmd.setViewport(0, vk::Viewport{0.0f, 0.0f, float(extent.width), float(extent.height), 1.0f, 1.0f});
  drawFullscreenTriangle(cmd);
}

vk::ClearColorValue diffuseClearValue(glm::vec3 backgroundLinear) {
  return vk::ClearColorValue{std::array<float, 4>{backgroundLinear.r, backgroundLinear.g, backgroundLinear.b, 0.0f}};
}

vk::DescriptorImageInfo sampled(vk::Sampler sampler, const vkx::Image& image) {
  return {.sampler = sampler, .imageView = *image.view, .imageLayout = vk::ImageLayout::eShaderReadOnlyOptimal};
}

}  // namespace sss
