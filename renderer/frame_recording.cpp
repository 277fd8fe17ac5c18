// The recorder of a frame's plan (frame_plan.h): walks each sample's nodes in order, moves the
// images a node samples to the shader-read layout (the barriers follow from the nodes'
// declarations), records the node's pass, submits the sample and waits for it, then applies
// what the sample leaves in the targets (commitSample) and reads the image back. The plan
// decides; nothing here chooses what to render.
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <functional>
#include <string>

#include "passes/compare_pass.h"
#include "passes/readback_pass.h"
#include "renderer_impl.h"
#include "sss_kernel.h"
#include "view_setup.h"

// Under valgrind --tool=callgrind, the CPU profile (RendererConfig::profilePassCpu) also dumps
// the instruction counts of each pass: deterministic, whatever else loads the machine.
#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#define SSS_CALLGRIND_DUMP(name) CALLGRIND_DUMP_STATS_AT(name)
#define SSS_CALLGRIND_START() CALLGRIND_START_INSTRUMENTATION
#else
#define SSS_CALLGRIND_DUMP(name) (void)(name)
#define SSS_CALLGRIND_START() (void)0
#endif

namespace sss {
namespace {

double processCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

// Computes the separable kernel into the target's uniform buffer when the parameters it depends
// on changed since the last frame (a camera drag changes none of them).
void updateKernel(const vkx::Context& ctx, RenderTarget::Impl& t, const SssParams& s) {
  const auto& k = t.kernelParams;
  if (k && k->samples == s.samples && k->strength == s.strength && k->falloff == s.falloff) return;
  auto taps = computeSeparableKernel(s.samples, glm::vec3(s.strength[0], s.strength[1], s.strength[2]),
                                     glm::vec3(s.falloff[0], s.falloff[1], s.falloff[2]));
  gpu::SeparableKernel kernel{};
  for (size_t i = 0; i < taps.size() && i < size_t(gpu::kMaxKernelTaps); ++i)
    kernel.taps[i] = glm::vec4(taps[i].weight, taps[i].offset);
  std::memcpy(t.kernel.mapped, &kernel, sizeof(kernel));
  t.kernel.flush(ctx.device());
  t.kernelParams = s;
}

vk::Rect2D vkRect(PixelRect r) { return vk::Rect2D{{r.x, r.y}, {r.width, r.height}}; }

// One frame's recording: the plan's samples in turn, each one command buffer (or several when
// it is cut: pass profiling, giving way).
class FrameRecording {
 public:
  FrameRecording(Renderer::Impl& r, RenderTarget::Impl& t, const FramePlan& plan, const FrameOptions& options,
                 const GpuModel* model, const GpuEnvironment* environment)
      : r_(r), t_(t), plan_(plan), options_(options), model_(model), environment_(environment) {}

  Frame run() {
    frame_.width = t_.extent.width;
    frame_.height = t_.extent.height;
    frame_.samples = plan_.samples;
    frame_.compared = plan_.compare;
    frame_.sceneReused = plan_.firstSample < plan_.samples;  // and'ed over the samples rendered
    for (const SamplePlan& step : plan_.steps)
      if (!recordSample(step)) {
        frame_.interrupted = true;
        frame_.rgba = nullptr;
        break;
      }
    return frame_;
  }

 private:
  RenderTarget::Impl& side(uint8_t s) { return s == 0 ? t_ : *t_.compareB; }

  vkx::Image& image(ImageRef ref) {
    RenderTarget::Impl& st = side(ref.side);
    switch (ref.image) {
      case Img::Diffuse: return st.diffuse;
      case Img::Specular: return st.specular;
      case Img::Depth: return st.depth;
      case Img::SssScratch: return st.sssA;
      case Img::Bloom: return st.bloomA;
      case Img::Ldr: return st.ldr;
      case Img::Output: return st.output;
      case Img::Accum: return st.accum;
      case Img::NoShadow: return r_.noShadow;
      default: return st.shadowMaps[uint8_t(ref.image) - uint8_t(Img::Shadow0)];
    }
  }

  void beginCommands() {
    t_.cmd.reset();
    t_.cmd.begin({.flags = vk::CommandBufferUsageFlagBits::eOneTimeSubmit});
  }
  void runRecorded() {
    t_.cmd.end();
    r_.submitAndWait(t_.cmd, t_.fence);
  }

  // Records, submits and completes one sample; false when it gave way (nothing committed).
  bool recordSample(const SamplePlan& step) {
    beginCommands();
    passCpu_.clear();
    cpuMark_ = processCpuMs();
    std::function<void(const std::string&)> afterPass;
    // (with valgrind --instr-atstart=no, start-up and its shader compiles run uninstrumented)
    if (r_.profilePassCpu) SSS_CALLGRIND_START();
    if (r_.profilePassCpu)
      afterPass = [this](const std::string& pass) {
        runRecorded();
        SSS_CALLGRIND_DUMP(pass.c_str());
        beginCommands();
        const double now = processCpuMs();
        passCpu_.push_back(now - cpuMark_);
        cpuMark_ = now;
      };
    FrameRecorder rec(t_.cmd, *t_.queries, RenderTarget::Impl::kMaxTimestamps, afterPass);
    if (step.renders) beginSides(step);
    readbackBuffer_ = nullptr;
    for (const PassNode& node : step.passes) {
      if (node.kind == PassKind::GiveWay) {
        runRecorded();
        if (options_.interrupted && options_.interrupted()) return false;
        beginCommands();
        continue;
      }
      rec.setPassPrefix(node.kind == PassKind::Merge || node.kind == PassKind::Readback
                            ? std::string()
                            : plan_.sides[node.side].passPrefix);
      for (const ImageRead& read : node.reads)
        if (read.as == ReadAs::Sampled) readAsTextures(rec.cmd(), {&image(read.ref)});
      recordNode(rec, step, node);
    }
    if (step.renders)
      for (const SideSample& ss : step.sides) {
        frame_.sceneReused = frame_.sceneReused && ss.sceneReused;
        frame_.shadowMapsRendered += ss.shadowMapsRendered;
      }
    t_.cmd.end();
    const auto submitted = std::chrono::steady_clock::now();
    r_.submitAndWait(t_.cmd, t_.fence);
    frame_.submitToFenceMs +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - submitted).count();
    addTimings(rec);
    // Completed: what the images now hold may be reused by the next sample or frame.
    if (step.renders)
      for (size_t i = 0; i < plan_.sides.size(); ++i) commitSample(side(uint8_t(i)).held, plan_, step, i);
    if (readbackBuffer_) {
      readbackBuffer_->invalidate(r_.ctx.device());
      t_.nextReadback ^= 1u;
      frame_.rgba = static_cast<const uint8_t*>(readbackBuffer_->mapped);
    }
    return true;
  }

  // Each side's uniforms and kernel for the sample, and its held scene cleared: its images are
  // about to change.
  void beginSides(const SamplePlan& step) {
    frame_.gbufferShared = frame_.gbufferShared || step.shareGBuffer;
    frame_.compositePixels = 0;
    for (size_t i = 0; i < step.sides.size(); ++i) {
      RenderTarget::Impl& st = side(uint8_t(i));
      const SideSample& ss = step.sides[i];
      std::memcpy(st.frameUniforms.mapped, &ss.uniforms, sizeof(ss.uniforms));
      st.frameUniforms.flush(r_.ctx.device());
      updateKernel(r_.ctx, st, plan_.sides[i].params.sss);
      beginSampleState(st.held, ss);
      draws_[i].reset();
    }
  }

  const Renderer::Impl::SceneDraws& drawsOf(uint8_t s) {
    if (!draws_[s]) draws_[s] = r_.sceneDraws(plan_.sides[s].params, model_);
    return *draws_[s];
  }

  void recordNode(FrameRecorder& rec, const SamplePlan& step, const PassNode& node) {
    RenderTarget::Impl& st = side(node.side);
    const SideSample& ss = step.sides[node.side];
    const RenderParams& params = plan_.sides[node.side].params;
    const Samplers s = r_.samplers();
    switch (node.kind) {
      case PassKind::AddLdrToMean: return r_.accumulation.accumulate(rec, st, s, 1);
      case PassKind::Shadow: {
        const ShadowPlan& shadow = ss.shadows[node.light];
        vkx::Image& map = st.shadowMap(r_.ctx, node.light, uint32_t(params.shadows.mapSize));
        return r_.shadows.record(rec, map, shadow.key.viewProj, drawsOf(node.side).casters,
                                 "shadow_" + std::to_string(node.light), *r_.textureSampler);
      }
      case PassKind::GBuffer: return recordGBuffer(rec, step, node);
      case PassKind::Background: return recordBackground(rec, step, node);
      case PassKind::SceneCopy: return recordSceneCopy(rec, t_, *t_.compareB, !step.writeDiffuseB);
      case PassKind::Sss: return recordSss(rec, st, *ss.sss);
      case PassKind::Bloom: {
        if (!ss.post.bloom) return (void)r_.bloom.recordCleared(rec, st);
        std::optional<BloomPass::Area> area;
        if (ss.post.rects) area = BloomPass::Area{vkRect(ss.post.rects->bright), vkRect(ss.post.rects->bloom)};
        return (void)r_.bloom.record(rec, st, s, st.diffuse, ss.post.threshold, ss.post.sigmaPixels, area);
      }
      case PassKind::Composite: {
        std::optional<vk::Rect2D> columns, shaded;
        if (ss.post.compositeColumns) columns = vkRect(*ss.post.compositeColumns);
        if (ss.post.rects) shaded = vkRect(ss.post.rects->composite);
        frame_.compositePixels += r_.composite.record(rec, st, s, st.diffuse, st.bloomA, params.debug.view,
                                                      ss.post.intensity, params.post, columns, shaded, kBackgroundColor);
        return;
      }
      case PassKind::Accumulate: return r_.accumulation.accumulate(rec, st, s, ss.accumulateAs);
      case PassKind::Resolve: return r_.accumulation.resolve(rec, st, s);
      case PassKind::Fxaa: return r_.fxaa.record(rec, st, s, ss.fxaaRect);
      case PassKind::Merge: return recordMerge(rec, t_, *t_.compareB, plan_.mergeSplit);
      case PassKind::Readback:
        readbackBuffer_ = &t_.readback[t_.nextReadback];
        return recordReadback(rec, t_, *readbackBuffer_);
      case PassKind::GiveWay: return;
    }
  }

  void recordGBuffer(FrameRecorder& rec, const SamplePlan& step, const PassNode& node) {
    const SideSample& ss = step.sides[node.side];
    std::array<vkx::Image*, gpu::kMaxLights> maps{};
    for (size_t l = 0; l < maps.size(); ++l) maps[l] = &image(node.reads[l].ref);
    vkx::Image* diffuseB = node.side == 0 && step.writeDiffuseB ? &t_.compareB->diffuse : nullptr;
    GBufferPass::EnvironmentImages env{&r_.noEnvironment, &r_.noEnvironment, &r_.noEnvironment, &r_.splitSumTable,
                                       &r_.white};
    if (environment_) {
      const SunMode sun = plan_.sides[node.side].params.environment.sun;
      const GpuEnvironment::Cubes& cubes = environment_->cubes(sun);
      // The level of detail gbuffer_shading.glsl reads the skin's roughness at, in the same
      // float arithmetic (skin.x times envRotation.z).
      const float lod = ss.uniforms.skin.x * ss.uniforms.envRotation.z;
      env = {&cubes.irradiance, &cubes.specular, &r_.specularAtLod(*options_.environment, sun, lod), &r_.splitSumTable,
             &environment_->referenceMap(sun)};
    }
    r_.gbuffer.record(rec, side(node.side), r_.samplers(), drawsOf(node.side).draws, ss.uniforms, kBackgroundColor,
                      maps, env, options_.interactive, diffuseB);
  }

  // The environment behind the side's model; and behind side B's, when A's G-buffer pass wrote
  // B's diffuse (the same background: B's environment settings equal A's then).
  void recordBackground(FrameRecorder& rec, const SamplePlan& step, const PassNode& node) {
    RenderTarget::Impl& st = side(node.side);
    const GpuEnvironment::Cubes& cubes = environment_->cubes(plan_.sides[node.side].params.environment.sun);
    r_.background.record(rec, st.diffuse, st.depth, st.frameUniforms, r_.samplers(), environment_->background,
                         cubes.specular);
    if (node.side == 0 && step.writeDiffuseB)
      r_.background.record(rec, t_.compareB->diffuse, st.depth, st.frameUniforms, r_.samplers(),
                           environment_->background, cubes.specular);
  }

  void recordSss(FrameRecorder& rec, RenderTarget::Impl& st, const SssPlan& sss) {
    const Samplers s = r_.samplers();
    // The six-Gaussian and reference kernels' scratch images are made on their first use.
    if (sss.kernel != SssKernel::Separable) st.sixGaussianScratch(r_.ctx);
    switch (sss.kernel) {
      case SssKernel::Reference: return r_.sssReference.record(rec, st, s, sss.uvPerMm, sss.rejectPerMetre, sss.rect);
      case SssKernel::SixGaussian:
        return r_.sssSixGaussian.record(rec, st, s, sss.uvPerMm, sss.rejectPerMetre, sss.rect);
      case SssKernel::Separable:
        return r_.sssSeparable.record(rec, st, sss.depthOfSideA ? t_.depth : st.depth, s, sss.uvPerMm, sss.samples,
                                      sss.rejectPerMetre, sss.rect, sss.tapShift);
    }
  }

  void addTimings(const FrameRecorder& rec) {
    const double msPerTick = r_.ctx.timestampPeriodNs() * 1e-6;
    const uint32_t count = rec.timestampCount();
    auto [result, stamps] = t_.queries.getResults<uint64_t>(0, count, count * sizeof(uint64_t), sizeof(uint64_t),
                                                            vk::QueryResultFlagBits::e64 | vk::QueryResultFlagBits::eWait);
    (void)result;
    for (uint32_t i = 0; i + 1 < count; ++i) {
      const double ms = double(stamps[i + 1] - stamps[i]) * msPerTick;
      const std::string& name = rec.passNames()[i];
      const double cpu = i < passCpu_.size() ? passCpu_[i] : 0.0;
      // Several samples in one call: one entry per pass name, the samples' times summed.
      auto it = std::find_if(frame_.passes.begin(), frame_.passes.end(), [&](const PassTiming& p) { return p.name == name; });
      if (it == frame_.passes.end()) frame_.passes.push_back({name, ms, cpu});
      else it->gpuMs += ms, it->cpuMs += cpu;
      if (name == "readback") frame_.readbackMs += ms;
      else frame_.gpuMs += ms;
    }
  }

  Renderer::Impl& r_;
  RenderTarget::Impl& t_;
  const FramePlan& plan_;
  const FrameOptions& options_;
  const GpuModel* model_;
  const GpuEnvironment* environment_;
  Frame frame_;
  std::vector<double> passCpu_;
  double cpuMark_ = 0.0;
  const vkx::Buffer* readbackBuffer_ = nullptr;
  std::array<std::optional<Renderer::Impl::SceneDraws>, 2> draws_;
};

}  // namespace

Frame Renderer::Impl::record(RenderTarget::Impl& t, const FramePlan& plan, const FrameOptions& options,
                             const GpuModel* model, const GpuEnvironment* environment) {
  // The transient images of a comparison's side B follow from the plan: made by the first
  // frame that compares, released by the first that does not (the previous frame has
  // completed: nothing uses them).
  if (plan.compare) {
    if (!t.compareB) t.compareB = std::make_unique<RenderTarget::Impl>(ctx, t.extent.width, t.extent.height, false);
  } else {
    t.compareB.reset();
  }
  if (plan.resetAccumulation)
    for (RenderTarget::Impl* st : {&t, t.compareB.get()})
      if (st) st->held.accumKey.reset(), st->held.accumSamples = 0, st->held.firstSampleInLdr = false;
  return FrameRecording(*this, t, plan, options, model, environment).run();
}

}  // namespace sss
