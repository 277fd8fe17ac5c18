// SSIM (Wang et al. 2004) on BT.601 luma, 8x8 windows every 4 pixels (the libvpx / x264 form),
// for comparing what a viewer sees of a JPEG and of a video frame against the uncompressed render.
#pragma once

#include <cstdint>
#include <vector>

namespace sss::bench {

// Luma (0..255, full range) of an RGBA or RGB image, `channels` bytes a pixel.
std::vector<uint8_t> luma(const uint8_t* pixels, uint32_t width, uint32_t height, int channels);

// Mean SSIM of two luma images of the same size; 1 when identical.
double ssim(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b, uint32_t width, uint32_t height);

}  // namespace sss::bench
