// Single-frame anti-aliasing (post.aa "fxaa"): FXAA 3.11 quality (shaders/fxaa.frag) from the
// composite's copy (target.antiAliasingSource()) into target.output, only inside a rectangle:
// outside the geometry's screen rectangle there is no geometric edge, and the composite already
// wrote those pixels of the output. Run on frames that hold one sample and show the final view,
// after the accumulation has taken the composite's output (refinement averages samples before
// anti-aliasing: the jitter is its anti-aliasing).
#pragma once

#include "passes/pass_common.h"
#include "render_target.h"
#include "view_setup.h"

namespace sss {

class FxaaPass {
 public:
  // Pixels the rectangle is grown by around the geometry: FXAA changes only pixels whose
  // 4-neighbourhood straddles an edge, and the geometry's rectangle (from its unjittered
  // triangles) is exact to a pixel; the margin covers rounding.
  static constexpr int32_t kMarginPx = 2;

  explicit FxaaPass(const vkx::Context& ctx);

  // target.antiAliasingSource() -> target.output within `rect` grown by kMarginPx (clamped to the target).
  void record(FrameRecorder& rec, RenderTarget::Impl& target, const Samplers& samplers, const PixelRect& rect) const;

 private:
  vk::raii::DescriptorSetLayout setLayout_;
  vk::raii::PipelineLayout layout_;
  vk::raii::Pipeline pipeline_;
};

}  // namespace sss
