// Headless readback (Sascha Willems' `renderheadless`): copy the RGBA8 output into the target's
// host-visible buffer `dst` (one of target.readback) and make the copy visible to the host once
// the fence signals.
#pragma once

#include "passes/pass_common.h"
#include "render_target.h"

namespace sss {

void recordReadback(FrameRecorder& rec, RenderTarget::Impl& target, const vkx::Buffer& dst);

}  // namespace sss
