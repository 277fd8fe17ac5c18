// The sss-render command as a user runs it: exit codes, the messages for bad input, and the
// files it writes (decoded back and measured).
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <turbojpeg.h>

#include "glb_writer.h"
#include "hdr_writer.h"
#include "params.h"
#include "run_command.h"

namespace {

using sss::test::CommandResult;

// stdout and stderr together in `out`.
CommandResult run(const std::string& args) { return sss::test::runCommand(std::string(SSS_RENDER_BIN) + " " + args, true); }

std::string readFile(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

std::filesystem::path tempFile(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("sss_cli_" + std::to_string(::getpid()) + "_" + name);
}

TEST(SssRenderCli, PrintParamsAppliesSetsInOrder) {
  CommandResult r = run("--set sss.mode=six_gaussian --set camera.fovy=40 --set light.position=[0.1,0.2,0.3] --print-params");
  ASSERT_EQ(r.exitCode, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["sss"]["mode"], "six_gaussian");
  EXPECT_EQ(j["camera"]["fovy"], 40);
  EXPECT_EQ(j["light"]["position"], nlohmann::json::parse("[0.1,0.2,0.3]"));
  EXPECT_EQ(j["bloom"], sss::toJson(sss::RenderParams{})["bloom"]) << "untouched fields keep their defaults";
}

TEST(SssRenderCli, ParamsFileIsAPatch) {
  auto file = tempFile("params.json");
  std::ofstream(file) << R"({"skin":{"fitzpatrick":5,"brdf":"blinn_phong"}})";
  CommandResult r = run("--params " + file.string() + " --print-params");
  std::filesystem::remove(file);
  ASSERT_EQ(r.exitCode, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["skin"]["fitzpatrick"], 5);
  EXPECT_EQ(j["skin"]["brdf"], "blinn_phong");
}

TEST(SssRenderCli, BadInputNamesTheFieldAndFails) {
  struct Case {
    std::string args, expect;
  } cases[] = {
      {"--set camera.fovy=500 --print-params", "camera.fovy"},
      {"--set sss.mode=fast --print-params", "sss.mode"},
      {"--set camera.zoom=2 --print-params", "camera.zoom"},
      {"--set skin.fitzpatrick=2.5 --print-params", "skin.fitzpatrick"},
      {"--set light.position=[1,2] --print-params", "light.position"},
      {"--set nosuchvalue --print-params", "nosuchvalue"},
      {"--width 8 -o x.png", "--width"},
      {"--height 5000 -o x.png", "--height"},
      {"--quality 0 -o x.jpg", "--quality"},
      {"--samples 0 -o x.png", "--samples"},
      {"--samples 65 -o x.png", "1..64"},
      {"--samples many -o x.png", "--samples"},
      {"-o out.bmp", ".png"},
      {"--params /nonexistent/params.json --print-params", "/nonexistent/params.json"},
      {"--frobnicate", "--frobnicate"},
  };
  for (const auto& c : cases) {
    CommandResult r = run(c.args);
    EXPECT_NE(r.exitCode, 0) << c.args;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << c.args << " printed: " << r.out;
  }
}

TEST(SssRenderCli, WritesAPngAndAJpegOfTheRequestedSize) {
  auto png = tempFile("head.png"), jpg = tempFile("head.jpg");
  CommandResult a = run("--width 96 --height 64 -o " + png.string());
  ASSERT_EQ(a.exitCode, 0) << a.out;
  std::string pngBytes = readFile(png);
  ASSERT_GT(pngBytes.size(), 33u);
  EXPECT_EQ(pngBytes.substr(1, 3), "PNG");
  auto be32 = [&](size_t at) {
    return (uint32_t(uint8_t(pngBytes[at])) << 24) | (uint32_t(uint8_t(pngBytes[at + 1])) << 16) |
           (uint32_t(uint8_t(pngBytes[at + 2])) << 8) | uint32_t(uint8_t(pngBytes[at + 3]));
  };
  EXPECT_EQ(be32(16), 96u);  // IHDR width
  EXPECT_EQ(be32(20), 64u);  // IHDR height

  CommandResult b = run("--width 80 --height 48 --quality 70 --set debug.view=diffuse -o " + jpg.string());
  ASSERT_EQ(b.exitCode, 0) << b.out;
  std::string jpgBytes = readFile(jpg);
  tjhandle tj = tjInitDecompress();
  int w = 0, h = 0, sub = 0, cs = 0;
  ASSERT_EQ(tjDecompressHeader3(tj, reinterpret_cast<const unsigned char*>(jpgBytes.data()),
                                static_cast<unsigned long>(jpgBytes.size()), &w, &h, &sub, &cs), 0);
  tjDestroy(tj);
  EXPECT_EQ(w, 80);
  EXPECT_EQ(h, 48);
  std::filesystem::remove(png);
  std::filesystem::remove(jpg);
}

TEST(SssRenderCli, SamplesAccumulateDeterministically) {
  // Equal parameters and sample count give equal bytes; more samples give another image (the
  // jittered samples resolve the edges differently).
  auto a = tempFile("s4a.png"), b = tempFile("s4b.png"), one = tempFile("s1.png");
  const std::string common = "--width 96 --height 64 --set camera.yaw=30 ";
  CommandResult ra = run(common + "--samples 4 -o " + a.string());
  ASSERT_EQ(ra.exitCode, 0) << ra.out;
  EXPECT_NE(ra.out.find("4 samples"), std::string::npos) << ra.out;
  CommandResult rb = run(common + "--samples 4 -o " + b.string());
  ASSERT_EQ(rb.exitCode, 0) << rb.out;
  CommandResult r1 = run(common + "--samples 1 -o " + one.string());
  ASSERT_EQ(r1.exitCode, 0) << r1.out;
  const std::string bytesA = readFile(a), bytesB = readFile(b), bytes1 = readFile(one);
  EXPECT_FALSE(bytesA.empty());
  EXPECT_EQ(bytesA, bytesB) << "--samples 4 twice gave different images";
  EXPECT_NE(bytesA, bytes1) << "--samples 4 rendered the same image as one sample";
  for (const auto& p : {a, b, one}) std::filesystem::remove(p);
}

TEST(SssRenderCli, InteractiveRendersTheInteractiveTier) {
  // The interactive tier filters shadows with one comparison instead of four: another image of
  // the same view, the same one each time; it is one sample, so --samples is refused.
  auto still = tempFile("still.png"), moving = tempFile("moving.png"), again = tempFile("moving2.png");
  const std::string common = "--width 128 --height 72 ";
  ASSERT_EQ(run(common + "-o " + still.string()).exitCode, 0);
  CommandResult r = run(common + "--interactive -o " + moving.string());
  ASSERT_EQ(r.exitCode, 0) << r.out;
  ASSERT_EQ(run(common + "--interactive -o " + again.string()).exitCode, 0);
  EXPECT_NE(readFile(still), readFile(moving)) << "--interactive rendered the still's image";
  EXPECT_EQ(readFile(moving), readFile(again));
  CommandResult bad = run(common + "--interactive --samples 4 -o " + moving.string());
  EXPECT_EQ(bad.exitCode, 2);
  EXPECT_NE(bad.out.find("--interactive renders one sample"), std::string::npos) << bad.out;
  for (const auto& p : {still, moving, again}) std::filesystem::remove(p);
}

TEST(SssRenderCli, CompareRendersBothSidesInOneImage) {
  // Split at the right edge the image is A's, byte for byte; at the left edge B's; in between
  // neither.
  const std::string common = "--width 96 --height 64 --set compare.enabled=true --set compare.b.debug.view=matte ";
  auto atOne = tempFile("c1.png"), atZero = tempFile("c0.png"), half = tempFile("ch.png"), a = tempFile("ca.png"),
       b = tempFile("cb.png");
  for (const auto& [args, file] : {std::pair{common + "--set compare.split=1", atOne},
                                   std::pair{common + "--set compare.split=0", atZero},
                                   std::pair{common + "--set compare.split=0.5", half},
                                   std::pair{std::string("--width 96 --height 64"), a},
                                   std::pair{std::string("--width 96 --height 64 --set debug.view=matte"), b}}) {
    CommandResult r = run(args + " -o " + file.string());
    ASSERT_EQ(r.exitCode, 0) << args << "\n" << r.out;
  }
  EXPECT_EQ(readFile(atOne), readFile(a)) << "split 1: not A";
  EXPECT_EQ(readFile(atZero), readFile(b)) << "split 0: not B";
  EXPECT_NE(readFile(half), readFile(a));
  EXPECT_NE(readFile(half), readFile(b));
  for (const auto& p : {atOne, atZero, half, a, b}) std::filesystem::remove(p);
}

}  // namespace

namespace {

// --model: a generated .glb is drawn instead of the head; a broken one is refused naming why.
TEST(SssRenderCli, ModelFileIsDrawnInsteadOfTheHead) {
  const auto glb = tempFile("scene.glb"), bad = tempFile("bad.glb");
  const auto headPng = tempFile("head.png"), modelPng = tempFile("model.png"), out = tempFile("never.png");
  {
    std::ofstream(glb, std::ios::binary) << sss::test::testSceneGlb();
    std::ofstream(bad, std::ios::binary) << "glTF but not really";
  }
  CommandResult head = run("--width 64 --height 48 -o " + headPng.string());
  CommandResult model = run("--width 64 --height 48 --model " + glb.string() + " -o " + modelPng.string());
  ASSERT_EQ(head.exitCode, 0) << head.out;
  ASSERT_EQ(model.exitCode, 0) << model.out;
  EXPECT_NE(readFile(headPng), readFile(modelPng));
  CommandResult refused = run("--width 64 --height 48 --model " + bad.string() + " -o " + out.string());
  EXPECT_EQ(refused.exitCode, 2);
  EXPECT_NE(refused.out.find("--model " + bad.string() + ": "), std::string::npos) << refused.out;
  EXPECT_FALSE(std::filesystem::exists(out));
  CommandResult missing = run("--model /nonexistent/x.glb -o " + out.string());
  EXPECT_EQ(missing.exitCode, 2);
  EXPECT_NE(missing.out.find("--model: cannot read /nonexistent/x.glb"), std::string::npos) << missing.out;
  for (const auto& p : {glb, bad, headPng, modelPng}) std::filesystem::remove(p);
}

// Framing: the test scene authored in centimetres (a root node scaling it by 100) is drawn at
// its suggested scale 0.01 and framed by its radius: the same picture as the scene in metres;
// with the scale given (1) it is not rescaled and fills the view with something else.
std::vector<unsigned char> decodeJpeg(const std::string& bytes) {
  tjhandle tj = tjInitDecompress();
  int w = 0, h = 0, sub = 0, cs = 0;
  tjDecompressHeader3(tj, reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), &w, &h, &sub, &cs);
  std::vector<unsigned char> rgb(size_t(w) * h * 3);
  tjDecompress2(tj, reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), rgb.data(), w, 0, h, TJPF_RGB, 0);
  tjDestroy(tj);
  return rgb;
}
double meanDiff(const std::vector<unsigned char>& a, const std::vector<unsigned char>& b) {
  if (a.size() != b.size() || a.empty()) return 1e9;
  double sum = 0;
  for (size_t i = 0; i < a.size(); ++i) sum += std::abs(int(a[i]) - int(b[i]));
  return sum / double(a.size());
}

TEST(SssRenderCli, ModelIsFramedUnlessScaleOrCameraAreGiven) {
  sss::test::GltfBuilder cm = sss::test::testScene();
  nlohmann::json& scene = cm.doc()["scenes"][0];
  cm.doc()["nodes"].push_back({{"name", "centimetres"}, {"scale", {100.0, 100.0, 100.0}}, {"children", scene["nodes"]}});
  scene["nodes"] = nlohmann::json::array({cm.doc()["nodes"].size() - 1});
  const auto metres = tempFile("metres.glb"), centimetres = tempFile("cm.glb");
  std::ofstream(metres, std::ios::binary) << sss::test::testSceneGlb();
  std::ofstream(centimetres, std::ios::binary) << cm.glb();
  const auto a = tempFile("a.jpg"), b = tempFile("b.jpg"), c = tempFile("c.jpg");
  const std::string size = "--width 96 --height 64 --set post.aa=none ";
  ASSERT_EQ(run(size + "--model " + metres.string() + " -o " + a.string()).exitCode, 0);
  ASSERT_EQ(run(size + "--model " + centimetres.string() + " -o " + b.string()).exitCode, 0);
  ASSERT_EQ(run(size + "--model " + centimetres.string() + " --set scene.model_scale=1 -o " + c.string()).exitCode, 0);
  const auto ia = decodeJpeg(readFile(a)), ib = decodeJpeg(readFile(b)), ic = decodeJpeg(readFile(c));
  EXPECT_LT(meanDiff(ia, ib), 1.0);
  EXPECT_GT(meanDiff(ia, ic), 10.0);
  for (const auto& p : {metres, centimetres, a, b, c}) std::filesystem::remove(p);
}

}  // namespace


// --environment: a built-in by id or name, or an .hdr/.exr file (its id the file's SHA-256, as
// in sssd's library), becomes params.environment.id and lights the frame; environment.id alone
// names a built-in too; a broken or missing file is refused naming why.
TEST(SssRenderCli, EnvironmentIsABuiltinOrAFile) {
  CommandResult byName = run("--environment 'Venice sunset' --print-params");
  ASSERT_EQ(byName.exitCode, 0) << byName.out;
  EXPECT_EQ(nlohmann::json::parse(byName.out)["environment"]["id"], "venice_sunset");
  CommandResult bySet = run("--set environment.id=Studio --print-params");
  ASSERT_EQ(bySet.exitCode, 0) << bySet.out;
  EXPECT_EQ(nlohmann::json::parse(bySet.out)["environment"]["id"], "studio_small_03");

  const auto hdr = tempFile("sky.hdr"), bad = tempFile("bad.hdr"), png = tempFile("env.png");
  const std::string sky = sss::test::writeHdr(sss::test::skyPixels(64, 32, 800.0f));
  std::ofstream(hdr, std::ios::binary) << sky;
  std::ofstream(bad, std::ios::binary) << sky.substr(0, sky.size() / 2);
  CommandResult file = run("--environment " + hdr.string() + " --print-params");
  ASSERT_EQ(file.exitCode, 0) << file.out;
  EXPECT_EQ(nlohmann::json::parse(file.out)["environment"]["id"].get<std::string>().size(), 64u);
  CommandResult rendered = run("--width 64 --height 36 --environment " + hdr.string() +
                               " --set environment.background=environment -o " + png.string());
  ASSERT_EQ(rendered.exitCode, 0) << rendered.out;
  EXPECT_TRUE(std::filesystem::exists(png));
  CommandResult refused = run("--environment " + bad.string() + " -o " + png.string());
  EXPECT_EQ(refused.exitCode, 2) << refused.out;
  EXPECT_NE(refused.out.find("--environment: " + bad.string() + ": truncated"), std::string::npos) << refused.out;
  CommandResult missing = run("--environment /nonexistent/sky.exr -o " + png.string());
  EXPECT_EQ(missing.exitCode, 2) << missing.out;
  EXPECT_NE(missing.out.find("cannot read /nonexistent/sky.exr"), std::string::npos) << missing.out;
  for (const auto& p : {hdr, bad, png}) std::filesystem::remove(p);
}
