// sss-converge as it is run by hand, at a small size (a smoke version of docs/convergence.md's
// commands, seconds): masks non-empty, refinement measurably closer to the supersampled
// reference, an image against itself infinitely close and against another finitely, the crops
// written at their size, and bad input named (a variant's name never leaves the crops folder).
#include <unistd.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_command.h"

namespace {

using sss::test::CommandResult;

CommandResult run(const std::string& args) { return sss::test::runCommand(std::string(SSS_CONVERGE_BIN) + " " + args); }

double psnr(const nlohmann::json& row, const char* region) {
  const auto& v = row.at(region).at("psnr_db");
  return v.is_string() && v == "inf" ? INFINITY : v.get<double>();
}

// Width and height from a PNG's IHDR chunk.
std::pair<uint32_t, uint32_t> pngSize(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::array<unsigned char, 24> h{};
  in.read(reinterpret_cast<char*>(h.data()), h.size());
  if (!in || h[1] != 'P' || h[12] != 'I') return {0, 0};
  auto be = [&](int o) { return uint32_t(h[o]) << 24 | uint32_t(h[o + 1]) << 16 | uint32_t(h[o + 2]) << 8 | h[o + 3]; };
  return {be(16), be(20)};
}

TEST(SssConvergeCli, RefinementApproachesTheSupersampledReference) {
  CommandResult r = run("--width 128 --height 72 --samples 1,16 --json");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["reference"]["width"], 512);
  EXPECT_EQ(j["reference"]["box_filter"], "linear light");
  EXPECT_GT(j["masks"]["edge_band"]["pixels"].get<int>(), 100);
  EXPECT_GT(j["masks"]["inner_skin"]["pixels"].get<int>(), 500);
  EXPECT_GT(j["masks"]["skin"]["pixels"].get<int>(), j["masks"]["inner_skin"]["pixels"].get<int>());
  EXPECT_EQ(j["masks"]["whole"]["pixels"], 128 * 72);
  ASSERT_EQ(j["results"].size(), 2u);
  const auto& one = j["results"][0];
  const auto& sixteen = j["results"][1];
  EXPECT_EQ(one["samples"], 1);
  EXPECT_EQ(sixteen["samples"], 16);
  for (const char* region : {"edge_band", "inner_skin", "skin", "whole"}) {
    EXPECT_TRUE(std::isfinite(psnr(one, region))) << region;
    EXPECT_GT(psnr(one, region), 10.0) << region;
  }
  // Aliasing is at the outline: the band is the farthest from the reference, and 16 jittered
  // samples bring it much closer (about 13 dB at 640x360).
  EXPECT_LT(psnr(one, "edge_band") + 5.0, psnr(one, "inner_skin"));
  EXPECT_GT(psnr(sixteen, "edge_band"), psnr(one, "edge_band") + 4.0);
  EXPECT_EQ(j["validation_messages"], 0);
}

TEST(SssConvergeCli, SameSizeComparisonAndCrops) {
  const auto dir = std::filesystem::temp_directory_path() / ("sss_converge_crops_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  CommandResult r = run(R"(--width 96 --height 54 --scale 1 --samples 2 --variant 'same={}' )"
                        R"(--variant 'turned={"camera":{"yaw":4}}' --crops )" + dir.string() +
                        " --crop 10,8 --crop-size 24 --zoom 3 --json");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["reference"]["box_filter"], "none");
  ASSERT_EQ(j["results"].size(), 2u);
  EXPECT_EQ(j["results"][0]["variant"], "same");
  for (const char* region : {"edge_band", "inner_skin", "skin", "whole"}) {
    EXPECT_TRUE(std::isinf(psnr(j["results"][0], region))) << "the view against itself, " << region;
    EXPECT_TRUE(std::isfinite(psnr(j["results"][1], region))) << "a turned camera, " << region;
  }
  for (const char* image : {"reference", "same_2", "turned_2"}) {
    auto size = pngSize(dir / (std::string("default_crop1_") + image + ".png"));
    EXPECT_EQ(size, std::make_pair(72u, 72u)) << image;
  }
  EXPECT_EQ(pngSize(dir / "default_crop1_strip.png"), std::make_pair(3u * 72u + 2u * 4u, 72u));
  EXPECT_EQ(pngSize(dir / "masks.png"), std::make_pair(96u, 54u));
  std::filesystem::remove_all(dir);
}

TEST(SssConvergeCli, BadInputNamesTheOptionAndFails) {
  struct Case {
    std::string args, expect;
  } cases[] = {
      {"--samples 16,4", "--samples"},
      {"--samples 0", "--samples"},
      {"--samples 1,65", "1..64"},
      {"--view sideways", "closeup"},
      {"--scale 8 --width 640", "4096"},
      {"--scale 0", "--scale"},
      {"--set camera.fovy=500", "camera.fovy"},
      {"--against sss.mode=fast", "sss.mode"},
      {"--variant 'x={\"sss\":'", "--variant x"},
      {"--variant 'x=[1]'", "JSON object"},
      {"--variant 'x={\"camera\":{\"zoom\":2}}'", "camera.zoom"},
      {"--variants all", "kernels"},
      {"--variant '../x={}'", "letters, digits"},
      {"--depth-step 0", "--depth-step"},
      {"--crop 5", "--crop"},
      {"--width", "needs a value"},
      {"--frobnicate", "--frobnicate"},
  };
  for (const auto& c : cases) {
    CommandResult r = run(c.args);
    EXPECT_EQ(r.exitCode, 2) << c.args;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << c.args;
  }
}

}  // namespace
