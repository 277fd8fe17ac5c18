// HDR environment files from untrusted bytes (renderer/scene/environment_file.h): .hdr and .exr
// made in code decode to the pixels written; every damaged or hostile file is refused with
// the kind and a message naming the cause, from the header where the header tells; the
// built-in list matches renderer/scene/environments.sha256; the thumbnail.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include <tinyexr.h>
#include <unistd.h>

#include "hdr_writer.h"
#include "scene/builtin_environments.h"
#include "scene/environment_file.h"

namespace sss {
namespace {

using test::HdrPixels;
using Kind = EnvironmentFileError::Kind;

void expectRefused(const std::string& bytes, Kind kind, const std::vector<std::string>& mentions,
                   const EnvironmentLimits& limits = {}) {
  try {
    decodeEnvironmentFile(bytes, "map", limits);
    ADD_FAILURE() << "decoded, but should have been refused";
  } catch (const EnvironmentFileError& e) {
    EXPECT_EQ(int(e.kind()), int(kind)) << e.what();
    const std::string message = e.what();
    EXPECT_EQ(message.rfind("map: ", 0), 0u) << message;
    for (const auto& m : mentions) EXPECT_NE(message.find(m), std::string::npos) << "want '" << m << "' in: " << message;
  }
}

TEST(EnvironmentFile, HdrDecodesToThePixelsWritten) {
  const HdrPixels sky = test::skyPixels(64, 32, 500.0f);
  EnvironmentFileInfo info;
  const EnvironmentImage map = decodeEnvironmentFile(test::writeHdr(sky), "sky.hdr", {}, &info);
  EXPECT_EQ(info.format, EnvironmentFormat::Hdr);
  ASSERT_EQ(map.width, 64u);
  ASSERT_EQ(map.height, 32u);
  ASSERT_EQ(map.rgb.size(), sky.rgb.size());
  // RGBE: an 8-bit mantissa each, on the pixel's largest component's exponent.
  for (size_t i = 0; i < sky.rgb.size(); ++i) {
    const size_t p = i / 3 * 3;
    const float largest = std::max({sky.rgb[p], sky.rgb[p + 1], sky.rgb[p + 2]});
    ASSERT_NEAR(map.rgb[i], sky.rgb[i], largest * 2.0f / 256.0f) << "value " << i;
  }
}

TEST(EnvironmentFile, ExrDecodesHalfAndFloatChannels) {
  const HdrPixels sky = test::skyPixels(64, 32, 500.0f);
  for (bool half : {true, false})
    for (int compression : {TINYEXR_COMPRESSIONTYPE_NONE, TINYEXR_COMPRESSIONTYPE_ZIP, TINYEXR_COMPRESSIONTYPE_PIZ}) {
      SCOPED_TRACE(std::to_string(half) + " " + std::to_string(compression));
      EnvironmentFileInfo info;
      const EnvironmentImage map = decodeEnvironmentFile(test::writeExr(sky, half, compression), "sky.exr", {}, &info);
      EXPECT_EQ(info.format, EnvironmentFormat::Exr);
      ASSERT_EQ(map.width, 64u);
      ASSERT_EQ(map.height, 32u);
      for (size_t i = 0; i < sky.rgb.size(); ++i)
        ASSERT_NEAR(map.rgb[i], sky.rgb[i], half ? sky.rgb[i] * 1e-3f + 1e-4f : 0.0f) << "value " << i;
    }
}

TEST(EnvironmentFile, InspectReadsTheHeaderOnly) {
  // A header that promises 1024 x 512 pixels and holds none is inspected fine, refused on decode.
  const std::string header = test::hdrHeaderClaiming(1024, 512);
  const EnvironmentFileInfo info = inspectEnvironmentFile(header, "h", {});
  EXPECT_EQ(info.width, 1024u);
  EXPECT_EQ(info.height, 512u);
  expectRefused(header, Kind::Invalid, {"truncated", "scan line 0 of 512"});
}

TEST(EnvironmentFile, RefusesEveryDamagedOrHostileFile) {
  const std::string hdr = test::writeHdr(test::skyPixels(64, 32));
  const std::string exr = test::writeExr(test::skyPixels(64, 32));
  HdrPixels nan = test::skyPixels(64, 32), inf = nan;
  nan.rgb[3 * (5 * 64 + 7) + 1] = std::numeric_limits<float>::quiet_NaN();
  inf.rgb[3 * (9 * 64 + 2)] = std::numeric_limits<float>::infinity();
  std::string noFormat = hdr;
  noFormat.replace(noFormat.find("FORMAT="), 7, "FORMAX=");

  expectRefused("", Kind::Invalid, {"empty"});
  expectRefused("GIF89a.........", Kind::Unsupported, {"not a Radiance .hdr", "OpenEXR", "GIF89a"});
  expectRefused("#?RADIANCX\n", Kind::Unsupported, {"not a Radiance .hdr file"});
  std::string crlf = hdr;
  for (size_t at = crlf.find('\n'); at < crlf.find("-Y"); at = crlf.find('\n', at + 2)) crlf.insert(at, "\r");
  expectRefused(crlf, Kind::Invalid, {"CR LF", "text mode"});
  expectRefused(noFormat, Kind::Unsupported, {"no FORMAT=32-bit_rle_rgbe"});
  expectRefused("#?RADIANCE\nFORMAT=32-bit_rle_xyze\n\n-Y 8 +X 16\n", Kind::Unsupported, {"32-bit_rle_xyze"});
  expectRefused("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n+Y 8 +X 16\n", Kind::Unsupported, {"'+Y 8 +X 16'", "-Y HEIGHT +X WIDTH"});
  expectRefused("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n", Kind::Invalid, {"truncated or corrupt Radiance header"});
  expectRefused("#?RADIANCE\n" + std::string(2000, 'x') + "\n", Kind::Invalid, {"at most 1000 characters"});
  expectRefused(hdr.substr(0, hdr.size() / 2), Kind::Invalid, {"truncated", "scan line", "of 32"});
  expectRefused(hdr.substr(0, hdr.size() - 1), Kind::Invalid, {"truncated", "scan line 31 of 32"});
  expectRefused(test::hdrHeaderClaiming(8193, 4096), Kind::Limit, {"8193 x 4096", "8192 x 4096", "--max-environment-size"});
  expectRefused(test::hdrHeaderClaiming(100000, 50000), Kind::Limit, {"100000 x 50000"});
  expectRefused(test::hdrHeaderClaiming(64, 64), Kind::Invalid, {"64 x 64", "twice as wide as it is tall"});
  expectRefused(test::hdrHeaderClaiming(8, 4), Kind::Invalid, {"at least 16 x 8"});
  expectRefused(test::hdrHeaderClaiming(8192, 4096, 1 << 20), Kind::Limit, {"decompression bomb"});
  EnvironmentLimits small;
  small.maxWidth = 32;
  small.maxHeight = 16;
  expectRefused(hdr, Kind::Limit, {"64 x 32", "32 x 16"}, small);

  expectRefused(exr.substr(0, exr.size() - 20), Kind::Invalid, {"OpenEXR"});
  expectRefused(exr.substr(0, 40), Kind::Invalid, {"OpenEXR header"});
  expectRefused(test::writeExr(nan), Kind::Invalid, {"pixel (7, 5) is NaN"});
  expectRefused(test::writeExr(inf), Kind::Invalid, {"pixel (2, 9) is infinite"});
  // The bomb: a small file whose data window declares 8192 x 4096 pixels (or far more).
  expectRefused(test::exrWithDataWindow(exr, 8192, 4096), Kind::Limit, {"8192 x 4096", "decompression bomb"});
  expectRefused(test::exrWithDataWindow(exr, 1 << 20, 1 << 19), Kind::Limit, {"1048576 x 524288", "--max-environment-size"});
  expectRefused(test::exrWithDataWindow(exr, 8193, 4096), Kind::Limit, {"8193 x 4096"});
  EnvironmentLimits few;
  few.maxDecodedBytes = 64 * 32 * 4 * 4;
  expectRefused(test::writeExr(test::skyPixels(64, 32), true, 3, 2), Kind::Limit, {"5 channels", "--max-environment-size"}, few);
}

TEST(EnvironmentFile, NegativeValuesAreClamped) {
  HdrPixels sky = test::skyPixels(32, 16);
  sky.rgb[0] = -0.5f;
  const EnvironmentImage map = decodeEnvironmentFile(test::writeExr(sky, false), "neg.exr", {});
  EXPECT_EQ(map.rgb[0], 0.0f);
}

TEST(EnvironmentFile, ThumbnailIsTheMapExposedAndToneMapped) {
  const HdrPixels sky = test::skyPixels(256, 128, 0.0f);
  EnvironmentImage map{sky.width, sky.height, sky.rgb};
  const auto rgba = environmentThumbnail(map, 64, 32);
  ASSERT_EQ(rgba.size(), 64u * 32 * 4);
  auto px = [&](uint32_t x, uint32_t y, int c) { return int(rgba[(size_t(y) * 64 + x) * 4 + size_t(c)]); };
  EXPECT_GT(px(10, 4, 2), px(10, 4, 0)) << "the sky is blue";
  EXPECT_GT(px(10, 28, 0), px(10, 28, 2)) << "the ground is brown";
  EXPECT_EQ(px(10, 28, 3), 255);
  // Exposure: ten times the radiance gives the same picture.
  for (float& v : map.rgb) v *= 10.0f;
  const auto brighter = environmentThumbnail(map, 64, 32);
  for (size_t i = 0; i < rgba.size(); ++i) ASSERT_NEAR(int(brighter[i]), int(rgba[i]), 1) << i;
}

TEST(EnvironmentFile, BuiltinsAreTheHashListsMaps) {
  std::ifstream in(std::string(SSS_SOURCE_DIR) + "/renderer/scene/environments.sha256");
  ASSERT_TRUE(in);
  std::vector<std::pair<std::string, std::string>> listed;
  std::string hash, file;
  while (in >> hash >> file) listed.emplace_back(file, hash);
  ASSERT_EQ(listed.size(), builtinEnvironments().size());
  for (size_t i = 0; i < listed.size(); ++i) {
    EXPECT_EQ(builtinEnvironments()[i].relativePath, listed[i].first);
    EXPECT_EQ(builtinEnvironments()[i].sha256, listed[i].second);
  }
  ASSERT_NE(findBuiltinEnvironment("studio_small_03"), nullptr);
  EXPECT_EQ(findBuiltinEnvironment("Venice sunset"), &builtinEnvironments()[1]);
  EXPECT_EQ(findBuiltinEnvironment("none"), nullptr);
}

TEST(EnvironmentFile, BuiltinReadChecksTheHash) {
  const auto dir = std::filesystem::temp_directory_path() / ("sss_env_builtin_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir / "hdri");
  std::ofstream(dir / "hdri" / "venice_sunset_1k.hdr") << "not the sunset";
  const BuiltinEnvironment& venice = builtinEnvironments()[1];
  try {
    readBuiltinEnvironment(dir, venice);
    ADD_FAILURE() << "a wrong file was read";
  } catch (const AssetError& e) {
    EXPECT_NE(std::string(e.what()).find("is not the expected file"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(std::string(venice.sha256)), std::string::npos) << e.what();
  }
  try {
    readBuiltinEnvironment(dir, builtinEnvironments()[0]);
    ADD_FAILURE() << "a missing file was read";
  } catch (const AssetError& e) {
    EXPECT_NE(std::string(e.what()).find("is missing"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace sss
