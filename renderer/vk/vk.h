// The one include for Vulkan-Hpp in the renderer: RAII owners (vk::raii), designated
// initialisers for create-info structs, exceptions on failure (vk::SystemError).
#pragma once

#ifndef VULKAN_HPP_NO_CONSTRUCTORS
#define VULKAN_HPP_NO_CONSTRUCTORS
#endif
#include <vulkan/vulkan_raii.hpp>
