// Separable SSS (Jimenez et al. 2015): horizontal then vertical blur of the diffuse target with
// a kernel computed from the diffusion profile (11, 17 or 25 taps), scaled by linear depth, only
// on skin; optionally following the surface (depth-aware rejection, per-channel renormalisation).
#pragma once

#include <array>

#include <glm/glm.hpp>

#include "gpu_types.h"

#include "passes/pass_common.h"
#include "render_target.h"
#include "view_setup.h"

namespace sss {

class SssSeparablePass {
 public:
  static constexpr int kTapCounts[] = {11, 17, 25};

  explicit SssSeparablePass(const vkx::Context& ctx);

  // Blurs target.diffuse in place (via sssA) within `rect` (view_setup.h: sssPixelRect) using
  // the kernel in target.kernel with `taps` taps. `uvPerMm` is the UV offset of one profile
  // millimetre at depth 1 along x (horizontal pass) and y (vertical pass); rejectPerMetre > 0
  // follows the surface. Pixels outside `rect` are not skin and keep their G-buffer value.
  // `tapShift` (per pass, in [0, 1)) is added to each tap's pixel offset before it is floored:
  // 0.5 rounds to the nearest pixel (sss_separable.frag).
  // Only pixels with geometry are shaded: `geometryDepth` is the depth the frame's G-buffer was
  // drawn with (target.depth, or side A's for a comparison's side B that shares A's G-buffer).
  void record(FrameRecorder& rec, RenderTarget::Impl& target, vkx::Image& geometryDepth, const Samplers& samplers,
              glm::vec2 uvPerMm, int taps, float rejectPerMetre, const PixelRect& rect, glm::vec2 tapShift) const;

 private:
  void blur(FrameRecorder& rec, RenderTarget::Impl& t, const Samplers& s, vkx::Image& src, vkx::Image& dst,
            ColorAttachment::Load dstLoad, vkx::Image& geometryDepth, const gpu::SeparablePush& push, const vk::raii::Pipeline& pipeline, const PixelRect& rect,
            const char* name) const;
  vk::raii::DescriptorSetLayout setLayout_;
  vk::raii::PipelineLayout layout_;
  // [tap-count index][follow surface]
  std::array<std::array<vk::raii::Pipeline, 2>, 3> pipelines_{{{nullptr, nullptr}, {nullptr, nullptr}, {nullptr, nullptr}}};
};

}  // namespace sss
