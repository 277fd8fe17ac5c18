// The regions sss-converge measures, from the renderer's own debug views of the frame
// (`debug.view` "matte": 1 on skin; "depth": d / (d + 0.5 m), 0 on the background):
//   - edge band: pixels within `edgeBandRadius` px of the outline of the geometry against the
//     background, on both sides (a pixel is in it when a pixel of the other side lies within
//     that Chebyshev distance), where aliasing shows;
//   - inner skin: skin pixels with nothing but skin, and no depth step, within `innerMargin` px
//     (Chebyshev): the shading SSS and refinement must not move;
//   - skin: every skin pixel, its outline included (where a fast SSS kernel differs most from the
//     reference one: follow-surface rejection at the edges);
//   - whole: every pixel.
// Borders of the image are no edge: a face cut by the frame has no outline there.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "srgb_image.h"

namespace sss::bench {

struct PixelMask {
  uint32_t width = 0, height = 0;
  std::vector<uint8_t> in;  // 1 = measured
  size_t count() const;
};

struct MaskSettings {
  uint32_t edgeBandRadius = 2;
  uint32_t innerMargin = 4;
  // Neighbouring geometry pixels whose depth-view codes differ by more than this are a depth
  // step (an occluding outline inside the head: nose, ear). One code is about 9 mm at the
  // default camera distance, so a smooth surface never steps by more than a code or two.
  int depthStepCodes = 3;
};

struct FrameMasks {
  PixelMask edgeBand, innerSkin, skin, whole;
};

// Throws std::invalid_argument when the two views differ in size.
FrameMasks computeMasks(const RgbaImage& matteView, const RgbaImage& depthView, const MaskSettings& settings = {});

// The masks drawn over a dimmed frame (edge band red, inner skin green), to check them by eye.
RgbaImage drawMasks(const RgbaImage& frame, const FrameMasks& masks);

}  // namespace sss::bench
