// Headless Vulkan context (see context.h).
#include "vk/context.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <vector>

#include "renderer.h"

namespace sss::vkx {
namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

VKAPI_ATTR VkBool32 VKAPI_CALL onValidationMessage(
    VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT,
    const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  auto* counter = static_cast<Context::MessageCounter*>(user);
  counter->count.fetch_add(1);
  if (counter->print) {
    const char* level =
        (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) ? "error" : "warning";
    std::fprintf(stderr, "[vulkan validation %s] %s\n", level,
                 data && data->pMessage ? data->pMessage : "(no message)");
  }
  return VK_FALSE;
}

int typeRank(vk::PhysicalDeviceType type) {
  switch (type) {
    case vk::PhysicalDeviceType::eDiscreteGpu: return 0;
    case vk::PhysicalDeviceType::eIntegratedGpu: return 1;
    case vk::PhysicalDeviceType::eVirtualGpu: return 2;
    case vk::PhysicalDeviceType::eCpu: return 3;
    default: return 4;
  }
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

bool hasLayer(const vk::raii::Context& context, const char* name) {
  for (const auto& layer : context.enumerateInstanceLayerProperties())
    if (std::strcmp(layer.layerName, name) == 0) return true;
  return false;
}

std::string listDevices(const std::vector<DeviceCandidate>& candidates) {
  std::ostringstream out;
  for (const auto& c : candidates)
    out << "\n  " << c.index << ": " << c.name << " (" << Context::typeName(c.type) << ")";
  return out.str();
}

// The user's pick (index or case-insensitive name substring) or the best device by type.
uint32_t chooseDevice(const std::vector<DeviceCandidate>& candidates, const std::string& pick) {
  if (candidates.empty()) throw RendererError("no Vulkan physical device found (is mesa-vulkan-drivers installed?)");
  if (!pick.empty()) {
    bool numeric = std::all_of(pick.begin(), pick.end(), [](unsigned char c) { return std::isdigit(c); });
    if (numeric) {
      unsigned long index = std::strtoul(pick.c_str(), nullptr, 10);
      if (index < candidates.size()) return static_cast<uint32_t>(index);
      throw RendererError("device: index " + pick + " is out of range; devices:" + listDevices(candidates));
    }
    for (const auto& c : candidates)
      if (lower(c.name).find(lower(pick)) != std::string::npos) return c.index;
    throw RendererError("device: no device name contains \"" + pick + "\"; devices:" + listDevices(candidates));
  }
  auto best = std::min_element(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) {
    return typeRank(a.type) < typeRank(b.type);
  });
  return best->index;
}

// Everything the pipeline relies on, named so that a failure says what is missing.
void checkDeviceSupport(const vk::raii::PhysicalDevice& gpu, const std::string& name) {
  auto fail = [&](const std::string& what) {
    throw RendererError("Vulkan device \"" + name + "\" lacks " + what + ", which the renderer needs");
  };
  auto props = gpu.getProperties();
  if (props.apiVersion < VK_API_VERSION_1_3) fail("Vulkan 1.3");
  auto chain = gpu.getFeatures2<vk::PhysicalDeviceFeatures2, vk::PhysicalDeviceVulkan13Features>();
  const auto& f13 = chain.get<vk::PhysicalDeviceVulkan13Features>();
  if (!f13.dynamicRendering) fail("the dynamicRendering feature");
  if (!f13.synchronization2) fail("the synchronization2 feature");
  if (!chain.get<vk::PhysicalDeviceFeatures2>().features.independentBlend) fail("the independentBlend feature");
  bool pushDescriptor = false;
  for (const auto& ext : gpu.enumerateDeviceExtensionProperties())
    if (std::strcmp(ext.extensionName, VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME) == 0) pushDescriptor = true;
  if (!pushDescriptor) fail("the extension " VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME);
  if (!props.limits.timestampComputeAndGraphics) fail("timestamp queries on the graphics queue");

  struct FormatNeed {
    vk::Format format;
    vk::FormatFeatureFlags features;
    const char* what;
  };
  using F = vk::FormatFeatureFlagBits;
  const FormatNeed needs[] = {
      {vk::Format::eR16G16B16A16Sfloat, F::eColorAttachment | F::eColorAttachmentBlend | F::eSampledImage | F::eSampledImageFilterLinear, "R16G16B16A16_SFLOAT colour attachment with blending and linear filtering"},
      {vk::Format::eR32Sfloat, F::eColorAttachment | F::eSampledImage, "R32_SFLOAT colour attachment"},
      {vk::Format::eR8Unorm, F::eColorAttachment | F::eSampledImage, "R8_UNORM colour attachment"},
      {vk::Format::eR8G8B8A8Unorm, F::eColorAttachment | F::eTransferSrc, "R8G8B8A8_UNORM colour attachment with transfer source"},
      {vk::Format::eR8G8B8A8Srgb, F::eSampledImage | F::eSampledImageFilterLinear | F::eTransferDst, "R8G8B8A8_SRGB sampled texture with linear filtering"},
      {vk::Format::eR8G8B8A8Unorm, F::eSampledImage | F::eSampledImageFilterLinear | F::eTransferDst, "R8G8B8A8_UNORM sampled texture with linear filtering"},
      {vk::Format::eD32Sfloat, F::eDepthStencilAttachment | F::eSampledImage, "D32_SFLOAT sampled depth attachment (shadow maps)"},
  };
  for (const auto& need : needs) {
    auto fp = gpu.getFormatProperties(need.format);
    if ((fp.optimalTilingFeatures & need.features) != need.features) fail(std::string("format support: ") + need.what);
  }
}

}  // namespace

std::string Context::typeName(vk::PhysicalDeviceType type) {
  switch (type) {
    case vk::PhysicalDeviceType::eDiscreteGpu: return "discrete";
    case vk::PhysicalDeviceType::eIntegratedGpu: return "integrated";
    case vk::PhysicalDeviceType::eVirtualGpu: return "virtual";
    case vk::PhysicalDeviceType::eCpu: return "cpu";
    default: return "other";
  }
}

Context::Context(const ContextConfig& config) : counter_(std::make_unique<MessageCounter>()) {
  counter_->print = config.printValidationMessages;
  const char* envValidation = std::getenv("SSS_VALIDATION");
  bool validation = config.validation || (envValidation && std::strcmp(envValidation, "1") == 0);
  std::string pick = config.device;
  if (pick.empty()) {
    if (const char* env = std::getenv("SSS_DEVICE")) pick = env;
  }

  std::vector<const char*> layers;
  std::vector<const char*> extensions;
  if (validation) {
    if (!hasLayer(context_, kValidationLayer))
      throw RendererError(std::string("validation was requested but ") + kValidationLayer +
                          " is not installed (Debian package vulkan-validationlayers)");
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }
  vk::ApplicationInfo app{.pApplicationName = "sss", .applicationVersion = 1,
                          .pEngineName = "sss", .engineVersion = 1,
                          .apiVersion = VK_API_VERSION_1_3};
  using Sev = vk::DebugUtilsMessageSeverityFlagBitsEXT;
  using Type = vk::DebugUtilsMessageTypeFlagBitsEXT;
  vk::DebugUtilsMessengerCreateInfoEXT messengerInfo{
      .messageSeverity = Sev::eWarning | Sev::eError,
      .messageType = Type::eGeneral | Type::eValidation | Type::ePerformance,
      .pfnUserCallback = &onValidationMessage,
      .pUserData = counter_.get()};
  // Chained into the instance so that instance creation and destruction are validated too.
  vk::InstanceCreateInfo instanceInfo{
      .pNext = validation ? &messengerInfo : nullptr,
      .pApplicationInfo = &app,
      .enabledLayerCount = static_cast<uint32_t>(layers.size()),
      .ppEnabledLayerNames = layers.data(),
      .enabledExtensionCount = static_cast<uint32_t>(extensions.size()),
      .ppEnabledExtensionNames = extensions.data()};
  instance_ = vk::raii::Instance(context_, instanceInfo);
  if (validation) messenger_ = vk::raii::DebugUtilsMessengerEXT(instance_, messengerInfo);

  vk::raii::PhysicalDevices gpus(instance_);
  std::vector<DeviceCandidate> candidates;
  for (uint32_t i = 0; i < gpus.size(); ++i) {
    auto p = gpus[i].getProperties();
    candidates.push_back({i, p.deviceName.data(), p.deviceType});
  }
  uint32_t chosen = chooseDevice(candidates, pick);
  physicalDevice_ = std::move(gpus[chosen]);
  properties_ = physicalDevice_.getProperties();
  memory_ = physicalDevice_.getMemoryProperties();
  checkDeviceSupport(physicalDevice_, properties_.deviceName.data());

  auto families = physicalDevice_.getQueueFamilyProperties();
  auto it = std::find_if(families.begin(), families.end(), [](const auto& f) {
    return (f.queueFlags & vk::QueueFlagBits::eGraphics) && f.timestampValidBits > 0;
  });
  if (it == families.end())
    throw RendererError(std::string("Vulkan device \"") + properties_.deviceName.data() +
                        "\" has no graphics queue with timestamps");
  queueFamily_ = static_cast<uint32_t>(it - families.begin());

  float priority = 1.0f;
  vk::DeviceQueueCreateInfo queueInfo{.queueFamilyIndex = queueFamily_, .queueCount = 1,
                                      .pQueuePriorities = &priority};
  vk::PhysicalDeviceVulkan13Features features13{.synchronization2 = VK_TRUE,
                                                .dynamicRendering = VK_TRUE};
  const char* deviceExtensions[] = {VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME};
  // independentBlend: the six-Gaussian pass blends into one attachment and overwrites another.
  vk::PhysicalDeviceFeatures2 features{.pNext = &features13, .features = {.independentBlend = VK_TRUE}};
  vk::DeviceCreateInfo deviceInfo{.pNext = &features,
                                  .queueCreateInfoCount = 1,
                                  .pQueueCreateInfos = &queueInfo,
                                  .enabledExtensionCount = 1,
                                  .ppEnabledExtensionNames = deviceExtensions};
  device_ = vk::raii::Device(physicalDevice_, deviceInfo);
  queue_ = vk::raii::Queue(device_, queueFamily_, 0);
}

uint32_t Context::findMemoryType(uint32_t typeBits, vk::MemoryPropertyFlags required) const {
  for (uint32_t i = 0; i < memory_.memoryTypeCount; ++i)
    if ((typeBits & (1u << i)) && (memory_.memoryTypes[i].propertyFlags & required) == required) return i;
  throw RendererError("no Vulkan memory type with flags " + vk::to_string(required));
}

}  // namespace sss::vkx
