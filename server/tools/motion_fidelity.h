// sss-load --fidelity: how close the picture a person sees while dragging is to the still of the
// same pose. A frame streamed during the orbit (JPEG, or VP8 decoded from the stream's start as a
// browser does) is scaled up to the view's size as the web client's canvas does (bilinear,
// pixel centres aligned), then compared with the still that POST /api/render makes of that pose
// (lossless PNG, --fidelity-samples samples: 16, as stream.still_samples' default), over the
// model's pixels only (the depth debug view's non-zero pixels): PSNR on the 8-bit sRGB values,
// 10 log10(255^2 / MSE).
// No sockets here: the load session hands frames in and sss_load.cpp does the HTTP.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "vp8_decoder.h"

namespace sss::load {

struct RgbImage {
  uint32_t width = 0, height = 0;
  std::vector<uint8_t> rgb;  // 3 bytes a pixel, top row first
};

// nullopt when the bytes are not a JPEG (TurboJPEG, the decoder browsers use) or a PNG.
std::optional<RgbImage> decodeJpeg(std::span<const uint8_t> bytes);
std::optional<RgbImage> decodePng(std::span<const uint8_t> bytes);

// One access unit of a VP8 stream through `decoder` (a delta decodes only after its keyframe),
// as RGB; nullopt when libvpx refuses it.
std::optional<RgbImage> decodeVp8(bench::Vp8Decoder& decoder, std::span<const uint8_t> unit);

// Bilinear, with the source's pixel centres on the destination's (a canvas drawImage scaled up).
RgbImage scaleBilinear(const RgbImage& image, uint32_t width, uint32_t height);

// 1 where the depth debug view shows geometry (any channel above 0).
std::vector<uint8_t> geometryMask(const RgbImage& depthView);

// PSNR over the pixels where mask is 1; +infinity for equal pixels. Throws std::invalid_argument
// when the sizes differ or the mask is empty.
double psnrOverMask(const RgbImage& a, const RgbImage& b, const std::vector<uint8_t>& mask);

}  // namespace sss::load
