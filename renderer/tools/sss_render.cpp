// sss-render: renders one frame of the head offline (headless Vulkan) to PNG or JPEG.
//
//   sss-render [--params FILE|-] [--set KEY=VALUE]... [--width W] [--height H] [--quality Q]
//              [--samples N] [--interactive] [--model FILE.glb] [--device D] [--assets DIR]
//              [--print-params] -o out.png|out.jpg
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "image_codec.h"
#include "params.h"
#include "renderer.h"
#include "scene/assets.h"
#include "scene/builtin_head.h"
#include "scene/model.h"
#include "scene/model_import.h"

namespace {

constexpr const char* kUsage =
    "usage: sss-render [--params FILE|-] [--set KEY=VALUE]... [--width W] [--height H]\n"
    "                  [--quality Q] [--samples N] [--interactive] [--model FILE]\n"
    "                  [--device INDEX|NAME] [--assets DIR] [--print-params] -o OUT.png|OUT.jpg\n"
    "  --params FILE  JSON parameter patch (- reads standard input)\n"
    "  --set K=V      dotted parameter path, e.g. --set sss.mode=six_gaussian --set light.position=[0,1,2]\n"
    "  --width/--height  16..4096 (default 1280x720); --quality  JPEG quality 1..100 (default 90)\n"
    "  --samples N    accumulate N jittered samples, 1..64 (default 1: one anti-aliased frame)\n"
    "  --interactive  the interactive quality tier, what sssd streams while the view moves (one\n"
    "                 sample; render at stream.interactive_scale of the view's size to see its frames)\n"
    "  --model FILE   draw this .glb (or self-contained .gltf) instead of the built-in head, checked\n"
    "                 and limited as sssd checks an upload (docs/models.md); scene.* applies to it\n"
    "  --print-params print the effective parameters as JSON and exit\n";

int fail(const std::string& message) {
  std::cerr << "sss-render: " << message << "\n";
  return 2;
}

bool parseSize(const std::string& text, const char* name, int& out, std::string& error) {
  char* end = nullptr;
  long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0') {
    error = std::string(name) + ": expected an integer, got \"" + text + "\"";
    return false;
  }
  if (v < sss::Renderer::kMinSize || v > sss::Renderer::kMaxSize) {
    error = std::string(name) + ": " + text + " is outside " + std::to_string(sss::Renderer::kMinSize) + ".." +
            std::to_string(sss::Renderer::kMaxSize);
    return false;
  }
  out = static_cast<int>(v);
  return true;
}

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  std::string paramsFile, output, device, assets, modelFile;
  std::vector<std::string> sets;
  int width = 1280, height = 720, quality = 90;
  uint32_t samples = 1;
  bool printParams = false, interactive = false;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](const char* flag) -> const std::string* {
      if (i + 1 >= args.size()) return nullptr;
      (void)flag;
      return &args[++i];
    };
    std::string error;
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--print-params") {
      printParams = true;
    } else if (a == "--interactive") {
      interactive = true;
    } else if (a == "--params" || a == "--set" || a == "--width" || a == "--height" || a == "--quality" ||
               a == "--samples" || a == "--device" || a == "--assets" || a == "--model" || a == "-o" ||
               a == "--output") {
      const std::string* v = value(a.c_str());
      if (!v) return fail(a + " needs a value\n" + kUsage);
      if (a == "--params") paramsFile = *v;
      else if (a == "--set") sets.push_back(*v);
      else if (a == "--width" && !parseSize(*v, "--width", width, error)) return fail(error);
      else if (a == "--height" && !parseSize(*v, "--height", height, error)) return fail(error);
      else if (a == "--device") device = *v;
      else if (a == "--assets") assets = *v;
      else if (a == "--model") modelFile = *v;
      else if (a == "-o" || a == "--output") output = *v;
      else if (a == "--quality") {
        char* end = nullptr;
        long q = std::strtol(v->c_str(), &end, 10);
        if (v->empty() || *end != '\0' || q < 1 || q > 100) return fail("--quality: \"" + *v + "\" is not an integer 1..100");
        quality = static_cast<int>(q);
      } else if (a == "--samples") {
        char* end = nullptr;
        long n = std::strtol(v->c_str(), &end, 10);
        if (v->empty() || *end != '\0' || n < 1 || n > long(sss::Renderer::kMaxSamples))
          return fail("--samples: \"" + *v + "\" is not an integer 1.." +
                      std::to_string(sss::Renderer::kMaxSamples));
        samples = static_cast<uint32_t>(n);
      }
    } else {
      return fail("unknown argument \"" + a + "\"\n" + kUsage);
    }
  }

  sss::RenderParams params;
  nlohmann::json given = nlohmann::json::object();  // every patch applied, merged (for framing)
  if (!paramsFile.empty()) {
    std::string text;
    if (paramsFile == "-") {
      text.assign(std::istreambuf_iterator<char>(std::cin), {});
    } else {
      std::ifstream in(paramsFile, std::ios::binary);
      if (!in) return fail("--params: cannot read " + paramsFile);
      text.assign(std::istreambuf_iterator<char>(in), {});
    }
    nlohmann::json patch;
    if (auto err = sss::parseJson(text, patch)) return fail("--params " + paramsFile + ": " + err->message);
    if (auto err = sss::applyPatch(params, patch)) return fail("--params " + paramsFile + ": " + err->message);
    given.merge_patch(patch);
  }
  for (const auto& s : sets) {
    nlohmann::json patch = nlohmann::json::object();
    if (auto err = sss::addDottedAssignment(patch, s)) return fail("--set " + s + ": " + err->message);
    if (auto err = sss::applyPatch(params, patch)) return fail("--set " + s + ": " + err->message);
    given.merge_patch(patch);
  }
  if (printParams) {
    std::cout << sss::toJson(params).dump(2) << "\n";
    return 0;
  }
  if (interactive && samples > 1) return fail("--interactive renders one sample: it cannot take --samples " + std::to_string(samples));
  if (output.empty()) return fail("no output file: give -o OUT.png or -o OUT.jpg\n" + std::string(kUsage));
  bool png = endsWith(output, ".png");
  if (!png && !endsWith(output, ".jpg") && !endsWith(output, ".jpeg"))
    return fail("-o " + output + ": the file name must end in .png, .jpg or .jpeg");

  std::shared_ptr<const sss::ModelData> model;
  if (!modelFile.empty()) {
    std::ifstream in(modelFile, std::ios::binary);
    if (!in) return fail("--model: cannot read " + modelFile);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    try {
      model = std::make_shared<const sss::ModelData>(sss::importModel(bytes, modelFile, sss::ImportLimits{}));
    } catch (const std::exception& e) {
      return fail("--model " + modelFile + ": " + e.what());
    }
    for (const auto& warning : model->warnings) std::cerr << "sss-render: --model " << modelFile << ": " << warning << "\n";
  }
  // Framed as sssd frames a model change (docs/models.md), unless the patches set the camera
  // or the scale.
  if (model) {
    const bool setsScale = given.contains("scene") && given["scene"].is_object() && given["scene"].contains("model_scale");
    try {
      const auto head = sss::loadBuiltinHead(
          sss::resolveAssetDir(assets.empty() ? std::nullopt : std::optional<std::filesystem::path>(assets)), false);
      sss::frameModel(params, sss::boundingRadius(*model), model->suggestedScale(), sss::boundingRadius(head), setsScale,
                      given.contains("camera"));
    } catch (const std::exception& e) {
      return fail(e.what());
    }
  }
  try {
    sss::RendererConfig config;
    if (!assets.empty()) config.assetDir = assets;
    config.device = device;
    auto renderer = sss::Renderer::create(config);
    auto target = renderer->createTarget(width, height);
    sss::FrameOptions options;
    options.samples = samples;
    options.interactive = interactive;
    options.model = model;
    sss::Frame frame = renderer->render(*target, params, options);
    auto bytes = png ? sss::encodePng(frame.rgba, frame.width, frame.height)
                     : sss::encodeJpeg(frame.rgba, frame.width, frame.height, quality);
    std::ofstream out(output, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    if (!out) return fail("cannot write " + output);
    std::fprintf(stderr, "sss-render: %ux%u, %u sample%s, on %s, GPU %.1f ms, wrote %s (%zu bytes)\n",
                 frame.width, frame.height, frame.samples, frame.samples == 1 ? "" : "s",
                 renderer->deviceName().c_str(), frame.gpuMs, output.c_str(), bytes.size());
    if (renderer->validationMessageCount() > 0) {
      std::fprintf(stderr, "sss-render: %llu validation messages\n",
                   static_cast<unsigned long long>(renderer->validationMessageCount()));
      return 3;
    }
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  return 0;
}
