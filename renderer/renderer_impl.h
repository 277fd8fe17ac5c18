// Renderer::Impl: what the facade (renderer.h) hides. It owns the Vulkan context, the shared
// scene (meshes, textures, samplers), every pass and the device copies of uploaded models;
// renderer.cpp builds it, frame_recording.cpp records a frame's plan (frame_plan.h) with it.
// Internal to the renderer.
#pragma once

#include <array>
#include <cstdint>
#include <future>
#include <mutex>
#include <memory>
#include <unordered_map>
#include <vector>

#include <glm/glm.hpp>

#include "frame_plan.h"
#include "gpu_environment.h"
#include "gpu_model.h"
#include "passes/accumulate_pass.h"
#include "passes/background_pass.h"
#include "passes/bloom_pass.h"
#include "passes/composite_pass.h"
#include "passes/fxaa_pass.h"
#include "passes/gbuffer_pass.h"
#include "passes/shadow_pass.h"
#include "passes/sss_reference_pass.h"
#include "passes/sss_separable_pass.h"
#include "passes/sss_six_gaussian_pass.h"
#include "render_target.h"
#include "renderer.h"
#include "scene/mesh.h"
#include "vk/context.h"

namespace sss {

struct Renderer::Impl {
  // Member order is destruction order reversed: everything below `ctx` is destroyed first.
  vkx::Context ctx;
  vk::raii::CommandPool uploadPool;
  // Uploaded models on the device, by the address of their ModelData; an entry goes once every
  // owner of its ModelData has let go (checked at each render, when no frame is in flight).
  struct ModelEntry {
    std::weak_ptr<const ModelData> source;
    GpuModel gpu;
  };
  std::unordered_map<const ModelData*, ModelEntry> models;
  uint64_t nextModelSerial = 1;
  // Environments on the device, likewise by the address of their Environment.
  struct EnvironmentEntry {
    std::weak_ptr<const Environment> source;
    GpuEnvironment gpu;
    // The specular cube at the level of detail the skin's roughness reads (specularAtLod), by
    // sun mode: the last few asked for, since each step of a roughness slider asks for another.
    struct AtLod {
      SunMode sun;
      float lod;
      vkx::Image image;
      uint64_t lastUse;
    };
    std::vector<AtLod> specularAtLod;
  };
  std::unordered_map<const Environment*, EnvironmentEntry> environments;
  uint64_t nextEnvironmentSerial = 1;
  uint64_t specularAtLodUses = 0;
  vk::raii::Sampler linearClamp;
  vk::raii::Sampler nearestClamp;
  vk::raii::Sampler textureSampler;
  vk::raii::Sampler shadowSampler;
  vk::raii::Sampler environmentSampler;
  GpuMesh head, sphere, teapot;
  glm::mat4 headModel;
  // The head on the CPU (world positions, triangles): where SSS must run (sssPixelRect).
  std::vector<glm::vec3> headPositions;
  std::vector<uint32_t> headTriangles;
  // normalMap carries the specular map in its alpha: one texture fetch fewer per pixel.
  vkx::Image albedo, normalMap, white, flatNormal, noShadow;
  // The split-sum table every environment shares, and the cube bound when none lights a frame.
  vkx::Image splitSumTable, noEnvironment;
  float specularMapScale;
  ShadowPass shadows;
  GBufferPass gbuffer;
  SssSeparablePass sssSeparable;
  SssSixGaussianPass sssSixGaussian;
  SssReferencePass sssReference;
  BloomPass bloom;
  BackgroundPass background;
  CompositePass composite;
  AccumulatePass accumulation;
  FxaaPass fxaa;
  // The built-in head's, sphere's and teapot's meshes with their occlusion baked (on a thread
  // of its own, started once by startOcclusionBake: Renderer::prepareEnvironmentLighting, or
  // the first frame lit by an environment), uploaded in place of the first ones by
  // ensureOcclusion on the render thread. occlusionHead is the head's mesh until the bake
  // takes it; occlusionBake is written once, inside the once_flag's call.
  MeshData occlusionHead;
  std::once_flag occlusionStarted;
  std::future<std::array<MeshData, 3>> occlusionBake;
  bool occlusionUploaded = false;
  void startOcclusionBake();  // any thread
  void ensureOcclusion();     // render thread
  bool profilePassCpu = false;
  bool restrictPost = true;  // RendererConfig::postFullFrame off
  bool environmentReference = false;

  Impl(const RendererConfig& config, const MeshData& headMesh, const ImageData& albedoImage,
       const ImageData& normalImage, const ImageData& specularImage);

  // The built-in head's draw: skin, its specular map in the normal map's alpha.
  gpu::ObjectConstants headConstants() const {
    return {headModel, glm::vec4(1.0f), glm::vec4(1.0f), glm::vec4(1.0f, -1.0f, 0.0f, 0.0f)};
  }
  Samplers samplers() const {
    return {*linearClamp, *nearestClamp, *textureSampler, *shadowSampler, *environmentSampler};
  }

  // The GPU copy of `model` (made on first use), after dropping the copies nobody owns any
  // more; null for the built-in head.
  const GpuModel* gpuModel(const std::shared_ptr<const ModelData>& model);

  // The GPU copy of `environment` (made on first use), after dropping the copies nobody owns
  // any more; null for none.
  const GpuEnvironment* gpuEnvironment(const std::shared_ptr<const Environment>& environment);
  // The specular cube of `environment` (already on the device) at level of detail `lod`, one
  // level (environment.h: specularAtLod), made on first use. Four are kept an environment: a
  // frame asks for at most two (an A/B comparison's sides), so the one replaced is never one the
  // frame being recorded reads, and none is in flight between two renders.
  const vkx::Image& specularAtLod(const Environment& environment, SunMode sun, float lod);

  // What the plan measures rectangles on: the model drawn, or the head's CPU copy.
  SceneShape sceneShape(const GpuModel* model) const {
    return {model ? &model->shape : nullptr, headPositions, headTriangles};
  }

  // Records, submits and completes `plan` into `target` (frame_recording.cpp).
  Frame record(RenderTarget::Impl& target, const FramePlan& plan, const FrameOptions& options, const GpuModel* model,
               const GpuEnvironment* environment);

  // The draws of the G-buffer and the shadow maps' casters for one side's parameters.
  struct SceneDraws {
    std::vector<GBufferPass::Draw> draws;
    std::vector<ShadowPass::Caster> casters;
  };
  SceneDraws sceneDraws(const RenderParams& params, const GpuModel* model) const;

  void submitAndWait(const vk::raii::CommandBuffer& cmd, const vk::raii::Fence& fence) const;
};

}  // namespace sss
