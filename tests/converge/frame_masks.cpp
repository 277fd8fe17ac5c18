// Masks of sss-converge (see frame_masks.h).
#include "frame_masks.h"

#include <algorithm>
#include <cstdlib>
#include <numeric>
#include <stdexcept>

namespace sss::bench {

size_t PixelMask::count() const { return size_t(std::count(in.begin(), in.end(), uint8_t(1))); }

namespace {

// Square (Chebyshev) dilation by `radius`, separable: a row pass, then a column pass.
std::vector<uint8_t> dilate(const std::vector<uint8_t>& mask, uint32_t w, uint32_t h, uint32_t radius) {
  std::vector<uint8_t> rows(mask.size(), 0), out(mask.size(), 0);
  const int r = int(radius);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      if (!mask[size_t(y) * w + x]) continue;
      for (int dx = std::max(-r, -int(x)); dx <= r && int(x) + dx < int(w); ++dx) rows[size_t(y) * w + x + dx] = 1;
    }
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      if (!rows[size_t(y) * w + x]) continue;
      for (int dy = std::max(-r, -int(y)); dy <= r && int(y) + dy < int(h); ++dy) out[size_t(y + dy) * w + x] = 1;
    }
  return out;
}

}  // namespace

FrameMasks computeMasks(const RgbaImage& matteView, const RgbaImage& depthView, const MaskSettings& settings) {
  if (matteView.width != depthView.width || matteView.height != depthView.height)
    throw std::invalid_argument("masks: the matte and depth views differ in size");
  const uint32_t w = matteView.width, h = matteView.height;
  const size_t n = size_t(w) * h;
  FrameMasks m;
  m.skin = {w, h, std::vector<uint8_t>(n)};
  std::vector<uint8_t> geometry(n), background(n), notInner(n);
  for (size_t i = 0; i < n; ++i) {
    geometry[i] = depthView.rgba[i * 4] > 0;
    background[i] = !geometry[i];
    m.skin.in[i] = matteView.rgba[i * 4] >= 128;
    notInner[i] = !m.skin.in[i];
  }
  // Both pixels of a 4-neighbour pair across a depth step.
  auto step = [&](size_t i, size_t j) {
    if (geometry[i] && geometry[j] && std::abs(int(depthView.rgba[i * 4]) - int(depthView.rgba[j * 4])) > settings.depthStepCodes)
      notInner[i] = notInner[j] = 1;
  };
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      size_t i = size_t(y) * w + x;
      if (x + 1 < w) step(i, i + 1);
      if (y + 1 < h) step(i, i + w);
    }
  m.whole = {w, h, std::vector<uint8_t>(n, 1)};
  std::vector<uint8_t> nearGeometry = dilate(geometry, w, h, settings.edgeBandRadius);
  std::vector<uint8_t> nearBackground = dilate(background, w, h, settings.edgeBandRadius);
  std::vector<uint8_t> nearNotInner = dilate(notInner, w, h, settings.innerMargin);
  m.edgeBand = {w, h, std::vector<uint8_t>(n)};
  m.innerSkin = {w, h, std::vector<uint8_t>(n)};
  for (size_t i = 0; i < n; ++i) {
    m.edgeBand.in[i] = nearGeometry[i] && nearBackground[i];
    m.innerSkin.in[i] = !nearNotInner[i];
  }
  return m;
}

RgbaImage drawMasks(const RgbaImage& frame, const FrameMasks& masks) {
  RgbaImage out = frame;
  for (size_t i = 0; i < size_t(frame.width) * frame.height; ++i) {
    uint8_t* p = &out.rgba[i * 4];
    for (int c = 0; c < 3; ++c) p[c] = uint8_t(p[c] / 3);
    if (masks.edgeBand.in[i]) p[0] = 255;
    if (masks.innerSkin.in[i]) p[1] = uint8_t(std::min(255, p[1] + 128));
  }
  return out;
}

}  // namespace sss::bench
