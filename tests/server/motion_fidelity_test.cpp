// sss-load --fidelity's image side (server/tools/motion_fidelity.h), socket-free: the decoders
// read what the server's encoders write, the bilinear scale-up is a canvas's, and the PSNR
// counts only the mask's pixels.
#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "image_codec.h"
#include "motion_fidelity.h"
#include "stream/video_encoder.h"

using namespace sss::load;

namespace {

// A smooth picture (JPEG and VP8 keep it well) with a gradient in each channel.
std::vector<uint8_t> smoothRgba(uint32_t w, uint32_t h) {
  std::vector<uint8_t> rgba(size_t(w) * h * 4, 255);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      uint8_t* p = &rgba[(size_t(y) * w + x) * 4];
      p[0] = uint8_t(40 + 160 * x / w);
      p[1] = uint8_t(60 + 120 * y / h);
      p[2] = uint8_t(100 + 50 * (x + y) / (w + h));
    }
  return rgba;
}

RgbImage rgbOf(const std::vector<uint8_t>& rgba, uint32_t w, uint32_t h) {
  RgbImage out{w, h, std::vector<uint8_t>(size_t(w) * h * 3)};
  for (size_t i = 0; i < size_t(w) * h; ++i) std::copy_n(&rgba[i * 4], 3, &out.rgb[i * 3]);
  return out;
}

std::vector<uint8_t> allPixels(const RgbImage& image) {
  return std::vector<uint8_t>(size_t(image.width) * image.height, 1);
}

}  // namespace

TEST(MotionFidelity, DecodesTheServersJpegAndPng) {
  const uint32_t w = 96, h = 54;
  const auto rgba = smoothRgba(w, h);
  const RgbImage original = rgbOf(rgba, w, h);
  const auto png = sss::encodePng(rgba.data(), w, h);
  auto fromPng = decodePng(png);
  ASSERT_TRUE(fromPng);
  EXPECT_EQ(fromPng->rgb, original.rgb) << "PNG is lossless";
  const auto jpeg = sss::encodeJpeg(rgba.data(), w, h, 90);
  auto fromJpeg = decodeJpeg(jpeg);
  ASSERT_TRUE(fromJpeg);
  EXPECT_EQ(fromJpeg->width, w);
  EXPECT_GT(psnrOverMask(*fromJpeg, original, allPixels(original)), 35.0);
  EXPECT_FALSE(decodePng(jpeg)) << "a JPEG is no PNG";
  EXPECT_FALSE(decodeJpeg(std::vector<uint8_t>(png.begin(), png.begin() + 40)));
}

TEST(MotionFidelity, DecodesTheServersVp8StreamFromItsKeyframe) {
  const uint32_t w = 64, h = 36;
  const auto rgba = smoothRgba(w, h);
  sss::server::VideoEncoder encoder(w, h, sss::server::VideoSettings{});
  const auto key = encoder.encode(rgba.data(), 0, true);
  const auto delta = encoder.encode(rgba.data(), 33, false);
  {
    sss::bench::Vp8Decoder late;
    EXPECT_FALSE(decodeVp8(late, delta.bytes)) << "a delta frame without its keyframe";
  }
  sss::bench::Vp8Decoder decoder;
  auto first = decodeVp8(decoder, key.bytes);
  ASSERT_TRUE(first);
  auto second = decodeVp8(decoder, delta.bytes);
  ASSERT_TRUE(second);
  const RgbImage original = rgbOf(rgba, w, h);
  EXPECT_GT(psnrOverMask(*second, original, allPixels(original)), 30.0);
}

TEST(MotionFidelity, ScalesUpAsACanvasDoes) {
  // 2x1 -> 4x1: pixel centres 0.25 and 0.75 of the way across each source pixel's span.
  RgbImage two{2, 1, {0, 0, 0, 200, 100, 40}};
  RgbImage four = scaleBilinear(two, 4, 1);
  ASSERT_EQ(four.rgb.size(), 12u);
  EXPECT_EQ(four.rgb[0], 0);     // clamped at the edge
  EXPECT_EQ(four.rgb[3], 50);    // 0.25 of the way
  EXPECT_EQ(four.rgb[6], 150);   // 0.75
  EXPECT_EQ(four.rgb[9], 200);
  EXPECT_EQ(four.rgb[10], 100);
  const auto rgba = smoothRgba(32, 18);
  const RgbImage same = rgbOf(rgba, 32, 18);
  EXPECT_EQ(scaleBilinear(same, 32, 18).rgb, same.rgb) << "the same size is a copy";
}

TEST(MotionFidelity, PsnrCountsOnlyTheMasksPixels) {
  RgbImage a{2, 1, {10, 10, 10, 0, 0, 0}};
  RgbImage b{2, 1, {10, 10, 10, 255, 255, 255}};
  EXPECT_TRUE(std::isinf(psnrOverMask(a, b, {1, 0}))) << "the differing pixel is outside the mask";
  // One pixel off by 5 in every channel: MSE 25.
  RgbImage c{2, 1, {15, 15, 15, 0, 0, 0}};
  EXPECT_NEAR(psnrOverMask(a, c, {1, 1}), 10.0 * std::log10(255.0 * 255.0 / 12.5), 1e-9);
  EXPECT_NEAR(psnrOverMask(a, c, {1, 0}), 10.0 * std::log10(255.0 * 255.0 / 25.0), 1e-9);
  EXPECT_THROW(psnrOverMask(a, b, {0, 0}), std::invalid_argument);
  EXPECT_THROW(psnrOverMask(a, RgbImage{1, 1, {0, 0, 0}}, {1}), std::invalid_argument);
  RgbImage depth{3, 1, {0, 0, 0, 7, 7, 7, 0, 0, 1}};
  EXPECT_EQ(geometryMask(depth), (std::vector<uint8_t>{0, 1, 1}));
}
