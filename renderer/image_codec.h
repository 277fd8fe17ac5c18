// Image encoding for frames leaving the renderer: JPEG (TurboJPEG) and PNG (stb_image_write).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace sss {

// `rgba` is tightly packed RGBA8, top row first. quality 1..100 (JPEG, 4:2:0 subsampling).
// Throws std::runtime_error with TurboJPEG's message on failure.
std::vector<uint8_t> encodeJpeg(const uint8_t* rgba, uint32_t width, uint32_t height,
                                int quality);
std::vector<uint8_t> encodePng(const uint8_t* rgba, uint32_t width, uint32_t height);

}  // namespace sss
