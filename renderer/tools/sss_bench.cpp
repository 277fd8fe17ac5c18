// sss-bench: frame-time benchmark of the renderer, per SSS mode: GPU time per pass (timestamp
// queries), readback and JPEG encode time, median and p95 over N frames after a warm-up.
//
//   sss-bench [--width W] [--height H] [--frames N] [--quality Q] [--device D] [--assets DIR]
//             [--json] [--set KEY=VALUE]... [--modes off,separable,six_gaussian] [--no-features]
//             [--cold] [--cpu-passes] [--interactive] [--model FILE.glb] [--post-full-frame]
//             [--environment FILE|ID [--paired]]
//
// --model draws an uploaded-style glTF model instead of the built-in head (scene.* applies);
// every run reports `coverage`, the fraction of the frame's pixels that show geometry, so two
// scenes can be compared at equal coverage.
//
// --environment lights every mode with an HDR map (a built-in's id or name, or an .hdr/.exr),
// prepared before the timing starts as sssd prepares it; environment.* parameters come with
// --set (e.g. --set environment.background=environment). --paired renders every frame a second
// time without it, on a target of its own (so neither reuses the other's shadow maps), the two
// in alternating order, and reports the median of the pairs' ratios: on a host whose speed
// drifts from one second to the next, two runs one after the other differ by more than the
// environment costs, while the two frames of a pair see the same host.
//
// --set changes the base parameters of every mode (e.g. --set camera.distance=1.2), so one
// command measures a variant side by side with nothing else changed.
//
// Each frame turns the camera by a thousandth of a degree, as a drag does: the renderer skips
// work whose inputs did not change, so repeating identical frames would time only the
// post-processing. Shadow maps then come from the first frame (no light moves); --cold moves
// the key light a little every frame too, so they are re-rendered each time.
//
// --interactive renders interactive frames (the quality tier shown while the view moves,
// docs/pipeline.md) instead of first stills.
//
// --cpu-passes submits and waits after every pass and reports each pass's process CPU time
// (median) beside its GPU time: on lavapipe that is what a pass costs even while other work
// loads the machine, which GPU (wall) time is not.
//
// --post-full-frame runs bloom and the composite over the whole frame, as before they were
// limited to the pixels that are not background (RendererConfig::postFullFrame): the same
// image, for a side-by-side figure.
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "image_codec.h"
#include "params.h"
#include "renderer.h"
#include "scene/assets.h"
#include "scene/model.h"
#include "scene/model_import.h"
#include "tool_options.h"

namespace {

struct Stats {
  double median = 0, p95 = 0, min = 0;
};

// CPU time of the whole process (every lavapipe worker thread included), in ms. On a CPU device
// it is the frame's cost independent of other load on the machine, which wall time is not.
double processCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

Stats stats(std::vector<double> v) {
  if (v.empty()) return {};
  std::sort(v.begin(), v.end());
  auto at = [&](double q) { return v[std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5))]; };
  return {at(0.5), at(0.95), v.front()};
}

nlohmann::json toJson(const Stats& s) { return {{"median", s.median}, {"p95", s.p95}}; }

int fail(const std::string& message) {
  std::cerr << "sss-bench: " << message << "\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  uint32_t width = 1280, height = 720;
  long frames = 20, quality = 80;
  bool json = false, noFeatures = false, cold = false, cpuPasses = false, interactive = false,
       postFullFrame = false, paired = false;
  std::string device, assets, modelFile, environmentArg;
  std::vector<std::string> sets;
  std::string modeList = "off,separable,six_gaussian";
  sss::cli::CommandLine cli("sss-bench", "sss-bench: GPU and CPU time per pass of the renderer, per SSS mode "
                                         "(docs/commands.md)");
  sss::tools::addFrameSize(cli, width, height);
  cli.number("--frames", frames, 1L, 100000L, "frames measured per mode, after two warm-up frames");
  cli.number("--quality", quality, 1L, 100L, "JPEG quality of the encode that is timed");
  sss::tools::addDevice(cli, device);
  sss::tools::addAssets(cli, assets);
  cli.flag("--json", json, "print one JSON object instead of the table");
  sss::tools::addParameterSets(cli, sets, "every mode");
  cli.value("--modes", "LIST", "the modes to measure, of off,separable,six_gaussian", [&modeList](const std::string& v) {
       for (size_t at = 0; at <= v.size();) {
         const size_t comma = std::min(v.find(',', at), v.size());
         const std::string mode = v.substr(at, comma - at);
         if (mode != "off" && mode != "separable" && mode != "six_gaussian")
           return "lists '" + mode + "', not one of off, separable, six_gaussian";
         at = comma + 1;
       }
       modeList = v;
       return std::string();
     }).byDefault(modeList);
  cli.flag("--no-features", noFeatures, "skip the table of what each skin feature costs");
  cli.flag("--cold", cold, "move the key light every frame, so that the shadow maps are rendered each time");
  cli.flag("--cpu-passes", cpuPasses, "submit after every pass and report each pass's process CPU time");
  cli.flag("--interactive", interactive, "render interactive frames (the quality tier) instead of first stills");
  cli.text("--model", modelFile, "FILE", "measure this glTF model instead of the head");
  sss::tools::addEnvironment(cli, environmentArg);
  cli.flag("--paired", paired,
           "with --environment: render each frame without it too, alternately first, and report the ratio");
  cli.flag("--post-full-frame", postFullFrame,
           "run bloom and the composite over the whole frame, as before they were limited to the content");
  if (auto exitCode = cli.parseOrExit(argc, argv)) return *exitCode;
  if (paired && (environmentArg.empty() || environmentArg == sss::kNoEnvironment))
    return fail("--paired needs --environment FILE|ID (the frames it compares are with and without it)");
  const bool withFeatures = !noFeatures;

  nlohmann::json base = nlohmann::json::object();
  for (const auto& s : sets)
    if (auto err = sss::addDottedAssignment(base, s)) return fail("--set " + s + ": " + err->message);
  // Every mode starts from the --set parameters; its own patch goes on top.
  auto paramsFor = [&](const char* patch, sss::RenderParams& params) -> std::optional<std::string> {
    if (auto err = sss::applyPatch(params, base)) return "--set: " + err->message;
    nlohmann::json p;
    (void)sss::parseJson(patch, p);
    if (auto err = sss::applyPatch(params, p)) return err->message;
    return std::nullopt;
  };

  sss::FrameOptions options;
  options.interactive = interactive;
  // Every mode lit by the map, prepared as sssd prepares it (its preparation is not timed here).
  if (!environmentArg.empty() && environmentArg != sss::kNoEnvironment) {
    try {
      std::string id;
      options.environment = sss::tools::loadEnvironment(
          environmentArg, sss::resolveAssetDir(assets.empty() ? std::nullopt : std::optional<std::filesystem::path>(assets)),
          id);
      base["environment"]["id"] = id;
    } catch (const std::exception& e) {
      return fail(e.what());
    }
  }
  if (!modelFile.empty()) {
    std::ifstream in(modelFile, std::ios::binary);
    if (!in) return fail("--model: cannot read " + modelFile);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    try {
      options.model = std::make_shared<const sss::ModelData>(sss::importModel(bytes, modelFile, sss::ImportLimits{}));
    } catch (const std::exception& e) {
      return fail("--model " + modelFile + ": " + e.what());
    }
  }

  try {
    sss::RendererConfig config;
    if (!assets.empty()) config.assetDir = assets;
    config.device = device;
    config.profilePassCpu = cpuPasses;
    config.postFullFrame = postFullFrame;
    auto renderer = sss::Renderer::create(config);
    auto target = renderer->createTarget(width, height);
    std::unique_ptr<sss::RenderTarget> baselineTarget;
    if (paired) baselineTarget = renderer->createTarget(width, height);
    sss::FrameOptions baselineOptions = options;
    baselineOptions.environment = nullptr;
    nlohmann::json out = nlohmann::json::object();
    const std::pair<const char*, const char*> modes[] = {
        {"off", R"({"sss":{"enabled":false}})"},
        {"separable", R"({"sss":{"enabled":true,"mode":"separable"}})"},
        {"six_gaussian", R"({"sss":{"enabled":true,"mode":"six_gaussian"}})"}};
    for (const auto& [name, patch] : modes) {
      if (("," + modeList + ",").find("," + std::string(name) + ",") == std::string::npos) continue;
      sss::RenderParams params;
      if (auto err = paramsFor(patch, params)) return fail(*err);
      std::vector<double> render, readback, encode, wall, cpu, baseline, ratio;
      std::map<std::string, std::vector<double>> passes, passCpu;
      std::vector<std::string> order;
      const double yaw0 = params.camera.yaw;
      const double light0 = params.light.position[0];
      for (long f = -2; f < frames; ++f) {  // two warm-up frames
        params.camera.yaw = yaw0 + 1e-3 * double(f + 3);
        if (cold) params.light.position[0] = light0 + 1e-4 * double(f + 3);
        // The pair's baseline, the same frame without the environment: before the frame on even
        // frames, after it on odd ones.
        auto renderBaseline = [&] {
          sss::RenderParams without = params;
          without.environment.id = sss::kNoEnvironment;
          return renderer->render(*baselineTarget, without, baselineOptions).gpuMs;
        };
        double baselineMs = paired && f % 2 == 0 ? renderBaseline() : 0.0;
        auto t0 = std::chrono::steady_clock::now();
        double c0 = processCpuMs();
        sss::Frame frame = renderer->render(*target, params, options);
        double c1 = processCpuMs();
        auto t1 = std::chrono::steady_clock::now();
        auto jpeg = sss::encodeJpeg(frame.rgba, frame.width, frame.height, int(quality));
        auto t2 = std::chrono::steady_clock::now();
        if (paired && f % 2 != 0) baselineMs = renderBaseline();
        if (f < 0) continue;
        if (paired) {
          baseline.push_back(baselineMs);
          ratio.push_back(frame.gpuMs / baselineMs);
        }
        render.push_back(frame.gpuMs);
        readback.push_back(frame.readbackMs);
        wall.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
        cpu.push_back(c1 - c0);
        encode.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
        for (const auto& pass : frame.passes) {
          if (!passes.count(pass.name)) order.push_back(pass.name);
          passes[pass.name].push_back(pass.gpuMs);
          passCpu[pass.name].push_back(pass.cpuMs);
        }
      }
      nlohmann::json passJson = nlohmann::json::object(), passCpuJson = nlohmann::json::object();
      for (const auto& n : order) passJson[n] = stats(passes[n]).median;
      // The minimum too: contention only ever adds CPU time (cache misses, lock spinning).
      for (const auto& n : order) passCpuJson[n] = {{"median", stats(passCpu[n]).median}, {"min", stats(passCpu[n]).min}};
      out[name] = {{"render_ms", toJson(stats(render))},
                   {"readback_ms", toJson(stats(readback))},
                   {"encode_ms", toJson(stats(encode))},
                   {"frame_wall_ms", toJson(stats(wall))},
                   {"render_cpu_ms", toJson(stats(cpu))},
                   {"passes", passJson}};
      if (cpuPasses) out[name]["passes_cpu_ms"] = passCpuJson;
      if (paired) out[name]["paired"] = {{"baseline_render_ms", toJson(stats(baseline))}, {"ratio", toJson(stats(ratio))}};
      if (!json) {
        Stats r = stats(render), rb = stats(readback), e = stats(encode), w = stats(wall), c = stats(cpu);
        std::printf("%-13s render %7.1f ms (p95 %7.1f)  readback %5.1f (p95 %5.1f)  encode %5.1f (p95 %5.1f)  "
                    "frame wall %7.1f (p95 %7.1f)  render CPU %7.1f (p95 %7.1f)\n",
                    name, r.median, r.p95, rb.median, rb.p95, e.median, e.p95, w.median, w.p95, c.median, c.p95);
        if (paired)
          std::printf("    paired: without the environment %7.1f ms (p95 %7.1f); ratio %.3f (p95 %.3f)\n",
                      stats(baseline).median, stats(baseline).p95, stats(ratio).median, stats(ratio).p95);
        for (const auto& n : order) {
          if (cpuPasses)
            std::printf("    %-14s %7.2f ms   CPU %7.2f ms (min %7.2f)\n", n.c_str(), stats(passes[n]).median,
                        stats(passCpu[n]).median, stats(passCpu[n]).min);
          else
            std::printf("    %-14s %7.2f ms\n", n.c_str(), stats(passes[n]).median);
        }
      }
    }
    // What each skin-fidelity feature costs: the default frame (separable SSS, three lights,
    // two shadow maps, maps, transmittance, follow surface) against one feature changed.
    const std::pair<const char*, const char*> features[] = {
        {"default", "{}"},
        {"no_shadows", R"({"light":{"shadow":false},"lights":[{"position":[-0.45,0.05,0.35],"temperature":5600,"intensity":1,"shadow":false},{"position":[0.15,0.35,-0.55],"temperature":6500,"intensity":2.5,"shadow":false}]})"},
        {"single_light", R"({"lights":[]})"},
        {"no_transmittance", R"({"sss":{"transmittance":false}})"},
        {"no_normal_map", R"({"skin":{"normal_strength":0}})"},
        {"no_specular_map", R"({"skin":{"specular_map":false}})"},
        {"follow_surface_off", R"({"sss":{"follow_surface":false}})"},
        {"kernel_17", R"({"sss":{"samples":17}})"},
        {"kernel_25", R"({"sss":{"samples":25}})"},
        {"kelemen", R"({"skin":{"brdf":"kelemen"}})"},
        {"filmic", R"({"post":{"tonemap":"filmic"}})"}};
    nlohmann::json featureJson = nlohmann::json::object();
    long featureFrames = std::max(3L, frames / 2);
    for (const auto& [name, patch] : features) {
      if (!withFeatures) break;
      sss::RenderParams params;
      if (auto err = paramsFor(patch, params)) return fail(std::string(name) + ": " + *err);
      std::vector<double> render;
      const double yaw0 = params.camera.yaw;
      for (long f = -1; f < featureFrames; ++f) {
        params.camera.yaw = yaw0 + 1e-3 * double(f + 2);
        sss::Frame frame = renderer->render(*target, params, options);
        if (f >= 0) render.push_back(frame.gpuMs);
      }
      Stats r = stats(render);
      featureJson[name] = toJson(r);
      if (!json) std::printf("feature %-20s render %7.1f ms (p95 %7.1f)\n", name, r.median, r.p95);
    }
    if (withFeatures) out["features"] = featureJson;
    {
      // Coverage: the depth view is 0 exactly on the background.
      sss::RenderParams params;
      if (auto err = paramsFor(R"({"debug":{"view":"depth"}})", params)) return fail(*err);
      sss::Frame depth = renderer->render(*target, params, options);
      size_t covered = 0;
      for (size_t i = 0; i < depth.sizeBytes(); i += 4) covered += depth.rgba[i] > 0;
      out["coverage"] = double(covered) / double(size_t(width) * size_t(height));
      if (!json) std::printf("coverage %.3f of the frame\n", out["coverage"].get<double>());
    }
    if (!modelFile.empty()) {
      out["model"] = modelFile;
      out["model_gpu_bytes"] = renderer->gpuModelBytes();
      out["model_cpu_bytes"] = options.model->cpuBytes();
      out["model_triangles"] = options.model->triangleCount;
    }
    out["device"] = renderer->deviceName();
    // Every mode has run on this target: its images for all of them, plus the shadow maps.
    out["target_memory_bytes"] = target->deviceMemoryBytes();
    out["width"] = width;
    out["height"] = height;
    out["frames"] = frames;
    if (json) std::cout << out.dump(2) << "\n";
    else std::printf("device: %s, %ux%u, %ld frames per mode, JPEG quality %ld; render target %.1f MiB\n",
                     renderer->deviceName().c_str(), width, height, frames, quality,
                     double(target->deviceMemoryBytes()) / (1024.0 * 1024.0));
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  return 0;
}
