// Headless Vulkan context: an instance with no window-system extension, the choice of physical
// device (discrete > integrated > virtual > CPU, or the user's pick), one graphics queue,
// feature and format checks, and the validation messenger that counts every message.
//
// Destruction order matters and is the member order below, reversed: the device outlives
// everything created from it; the messenger outlives the device so that messages about
// leaked objects at device destruction are still counted.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "vk/vk.h"

namespace sss::vkx {

struct ContextConfig {
  std::string device;  // index or name substring; empty = best by type
  bool validation = false;
  bool printValidationMessages = true;
};

struct DeviceCandidate {
  uint32_t index;
  std::string name;
  vk::PhysicalDeviceType type;
};

class Context {
 public:
  explicit Context(const ContextConfig& config);

  const vk::raii::Device& device() const { return device_; }
  const vk::raii::PhysicalDevice& physicalDevice() const { return physicalDevice_; }
  const vk::raii::Queue& queue() const { return queue_; }
  uint32_t queueFamily() const { return queueFamily_; }
  const vk::PhysicalDeviceProperties& properties() const { return properties_; }
  const vk::PhysicalDeviceMemoryProperties& memoryProperties() const { return memory_; }
  double timestampPeriodNs() const { return properties_.limits.timestampPeriod; }

  uint64_t validationMessageCount() const { return counter_->count.load(); }

  // Memory type index with all `required` flags among `typeBits`; throws RendererError.
  uint32_t findMemoryType(uint32_t typeBits, vk::MemoryPropertyFlags required) const;

  static std::string typeName(vk::PhysicalDeviceType type);

  struct MessageCounter {
    std::atomic<uint64_t> count{0};
    bool print = true;
  };

 private:
  std::unique_ptr<MessageCounter> counter_;  // address handed to the messenger callback
  vk::raii::Context context_;
  vk::raii::Instance instance_{nullptr};
  vk::raii::DebugUtilsMessengerEXT messenger_{nullptr};
  vk::raii::PhysicalDevice physicalDevice_{nullptr};
  vk::PhysicalDeviceProperties properties_;
  vk::PhysicalDeviceMemoryProperties memory_;
  uint32_t queueFamily_ = 0;
  vk::raii::Device device_{nullptr};
  vk::raii::Queue queue_{nullptr};
};

}  // namespace sss::vkx
