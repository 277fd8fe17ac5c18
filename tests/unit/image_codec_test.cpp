// Frame codecs: JPEG and PNG round trips through independent decoders.
#include "image_codec.h"

#include <gtest/gtest.h>
#include <stb_image.h>
#include <turbojpeg.h>

#include <cstdlib>
#include <memory>
#include <string>

namespace {

std::vector<uint8_t> gradient(uint32_t w, uint32_t h) {
  std::vector<uint8_t> px(size_t(w) * h * 4);
  for (uint32_t y = 0; y < h; ++y) {
    for (uint32_t x = 0; x < w; ++x) {
      uint8_t* p = &px[(size_t(y) * w + x) * 4];
      p[0] = uint8_t(255 * x / (w - 1));
      p[1] = uint8_t(255 * y / (h - 1));
      p[2] = uint8_t(64 + 128 * (x + y) / (w + h - 2));
      p[3] = 255;
    }
  }
  return px;
}

TEST(ImageCodecTest, JpegRoundTrip) {
  const uint32_t w = 96, h = 64;  // not multiples of 16: exercises the partial MCUs
  const auto src = gradient(w, h);
  const std::vector<uint8_t> jpeg = sss::encodeJpeg(src.data(), w, h, 90);
  ASSERT_GT(jpeg.size(), 2u);
  EXPECT_EQ(jpeg[0], 0xFF);
  EXPECT_EQ(jpeg[1], 0xD8);  // SOI

  tjhandle d = tjInitDecompress();
  ASSERT_NE(d, nullptr);
  int jw = 0, jh = 0, sub = 0, cs = 0;
  ASSERT_EQ(tjDecompressHeader3(d, jpeg.data(), jpeg.size(), &jw, &jh, &sub, &cs), 0)
      << tjGetErrorStr2(d);
  EXPECT_EQ(jw, int(w));
  EXPECT_EQ(jh, int(h));
  EXPECT_EQ(sub, TJSAMP_420);
  std::vector<uint8_t> out(size_t(w) * h * 4);
  ASSERT_EQ(tjDecompress2(d, jpeg.data(), jpeg.size(), out.data(), jw, 0, jh, TJPF_RGBA, 0), 0)
      << tjGetErrorStr2(d);
  tjDestroy(d);

  double sumErr = 0.0;
  int maxErr = 0;
  for (size_t i = 0; i < out.size(); ++i) {
    if (i % 4 == 3) continue;
    const int e = std::abs(int(out[i]) - int(src[i]));
    sumErr += e;
    maxErr = std::max(maxErr, e);
  }
  EXPECT_LT(sumErr / (w * h * 3), 2.0);
  EXPECT_LT(maxErr, 24);
}

TEST(ImageCodecTest, JpegSmallerAtLowerQuality) {
  const auto src = gradient(128, 128);
  EXPECT_LT(sss::encodeJpeg(src.data(), 128, 128, 10).size(),
            sss::encodeJpeg(src.data(), 128, 128, 95).size());
}

TEST(ImageCodecTest, JpegRejectsBadQuality) {
  const auto src = gradient(16, 16);
  for (int q : {0, 101, -5}) {
    try {
      sss::encodeJpeg(src.data(), 16, 16, q);
      ADD_FAILURE() << "quality " << q << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("quality"), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(sss::encodeJpeg(src.data(), 16, 16, 1));
  EXPECT_NO_THROW(sss::encodeJpeg(src.data(), 16, 16, 100));
}

TEST(ImageCodecTest, RejectsEmptyImages) {
  const auto src = gradient(16, 16);
  EXPECT_THROW(sss::encodeJpeg(src.data(), 0, 16, 80), std::invalid_argument);
  EXPECT_THROW(sss::encodePng(src.data(), 16, 0), std::invalid_argument);
  EXPECT_THROW(sss::encodePng(nullptr, 16, 16), std::invalid_argument);
}

TEST(ImageCodecTest, PngRoundTripIsLossless) {
  const uint32_t w = 37, h = 23;
  auto src = gradient(w, h);
  for (size_t i = 3; i < src.size(); i += 4) src[i] = uint8_t(i * 7);  // varied alpha
  const std::vector<uint8_t> png = sss::encodePng(src.data(), w, h);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png[1], 'P');
  int pw = 0, ph = 0, pc = 0;
  std::unique_ptr<stbi_uc, void (*)(void*)> px(
      stbi_load_from_memory(png.data(), int(png.size()), &pw, &ph, &pc, 4), stbi_image_free);
  ASSERT_NE(px, nullptr) << stbi_failure_reason();
  EXPECT_EQ(pw, int(w));
  EXPECT_EQ(ph, int(h));
  EXPECT_EQ(pc, 4);
  EXPECT_TRUE(std::equal(src.begin(), src.end(), px.get()));
}

}  // namespace
