// glTF accessor reading (gltf_accessors.h). The counts, offsets and strides are attacker-chosen:
// all arithmetic is 64-bit with explicit limits, and the whole strided range must lie inside
// its buffer view before anything is read.
#include "scene/gltf_accessors.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace sss::gltf {
namespace {

constexpr uint64_t kSizeLimit = uint64_t(1) << 40;

const tinygltf::Accessor& accessorAt(const tinygltf::Model& m, int index, const std::string& label,
                                     const ImportContext& ctx) {
  if (index < 0 || static_cast<size_t>(index) >= m.accessors.size())
    ctx.invalid(label + ": accessor " + std::to_string(index) + " out of range (" +
                std::to_string(m.accessors.size()) + " accessors)");
  return m.accessors[static_cast<size_t>(index)];
}

uint64_t componentSize(int componentType) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;
  }
}

int typeComponents(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
      return 4;
    default:
      return 0;
  }
}

// The element bytes of a checked accessor: base pointer, stride.
struct Elements {
  const unsigned char* base = nullptr;
  uint64_t stride = 0;
  uint64_t count = 0;
};

Elements locate(const tinygltf::Model& m, const tinygltf::Accessor& acc, uint64_t elemSize,
                const std::string& label, uint64_t maxElements, const std::string& limitText,
                const ImportContext& ctx) {
  if (acc.sparse.isSparse) ctx.unsupported(label + ": sparse accessors are not supported");
  if (acc.count == 0) ctx.invalid(label + ": the accessor has no elements");
  if (acc.count > maxElements)
    ctx.limit(label + ": " + std::to_string(acc.count) + " elements, more than " + limitText);
  if (acc.bufferView < 0)
    ctx.unsupported(label + ": the accessor has no buffer view (all-zero accessors are not supported)");
  const std::string_view view = bufferViewBytes(m, acc.bufferView, label, ctx);
  const auto& bv = m.bufferViews[static_cast<size_t>(acc.bufferView)];
  const uint64_t stride = bv.byteStride != 0 ? uint64_t(bv.byteStride) : elemSize;
  if (stride < elemSize) ctx.invalid(label + ": byteStride " + std::to_string(stride) + " is smaller than an element");
  if (acc.count > kSizeLimit || stride > kSizeLimit || acc.byteOffset > kSizeLimit)
    ctx.invalid(label + ": size out of range");
  const uint64_t span = uint64_t(acc.byteOffset) + stride * (uint64_t(acc.count) - 1) + elemSize;
  if (span > view.size())
    ctx.invalid(label + ": reads " + std::to_string(span) + " bytes, past the end of its buffer view (" +
                std::to_string(view.size()) + " bytes)");
  return {reinterpret_cast<const unsigned char*>(view.data()) + acc.byteOffset, stride, acc.count};
}

float readComponent(const unsigned char* p, int componentType, bool normalized) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float f;
      std::memcpy(&f, p, 4);  // the data need not be aligned in a malformed file
      return f;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? float(p[0]) / 255.0f : float(p[0]);
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const auto v = static_cast<int8_t>(p[0]);
      return normalized ? std::max(float(v) / 127.0f, -1.0f) : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? float(v) / 65535.0f : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(float(v) / 32767.0f, -1.0f) : float(v);
    }
    default:
      return 0.0f;
  }
}

}  // namespace

std::vector<float> readFloatAccessor(const tinygltf::Model& m, int index, int components,
                                     const std::string& label, uint64_t maxElements,
                                     const std::string& limitText, const ImportContext& ctx) {
  const std::string where = label + " (accessor " + std::to_string(index) + ")";
  const tinygltf::Accessor& acc = accessorAt(m, index, label, ctx);
  if (typeComponents(acc.type) != components)
    ctx.invalid(where + ": expected type VEC" + std::to_string(components));
  const uint64_t compSize = componentSize(acc.componentType);
  if (compSize == 0 || acc.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
    ctx.invalid(where + ": component type " + std::to_string(acc.componentType) +
                " is not float or an 8/16-bit integer");
  const Elements e = locate(m, acc, compSize * uint64_t(components), where, maxElements, limitText, ctx);
  std::vector<float> out(size_t(e.count) * size_t(components));
  for (size_t i = 0; i < e.count; ++i)
    for (int c = 0; c < components; ++c)
      out[i * size_t(components) + size_t(c)] =
          readComponent(e.base + i * e.stride + size_t(c) * compSize, acc.componentType, acc.normalized);
  for (size_t i = 0; i < out.size(); ++i)
    if (!std::isfinite(out[i]))
      ctx.invalid(where + ": element " + std::to_string(i / size_t(components)) + " is not finite (NaN or infinity)");
  return out;
}

std::vector<uint32_t> readIndexAccessor(const tinygltf::Model& m, int index, size_t vertexCount,
                                        const std::string& label, uint64_t maxElements,
                                        const std::string& limitText, const ImportContext& ctx) {
  const std::string where = label + " (accessor " + std::to_string(index) + ")";
  const tinygltf::Accessor& acc = accessorAt(m, index, label, ctx);
  if (acc.type != TINYGLTF_TYPE_SCALAR) ctx.invalid(where + ": expected type SCALAR");
  const int ct = acc.componentType;
  if (ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
      ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
    ctx.invalid(where + ": component type must be unsigned byte, short or int");
  const uint64_t compSize = componentSize(ct);
  const Elements e = locate(m, acc, compSize, where, maxElements, limitText, ctx);
  std::vector<uint32_t> out(e.count);
  for (size_t i = 0; i < e.count; ++i) {
    const unsigned char* p = e.base + i * e.stride;
    uint32_t v = 0;
    if (compSize == 1) {
      v = p[0];
    } else if (compSize == 2) {
      uint16_t s;
      std::memcpy(&s, p, 2);
      v = s;
    } else {
      std::memcpy(&v, p, 4);
    }
    if (v >= vertexCount)
      ctx.invalid(where + ": index " + std::to_string(v) + " at position " + std::to_string(i) +
                  " exceeds vertex count " + std::to_string(vertexCount));
    out[i] = v;
  }
  return out;
}

uint64_t accessorCount(const tinygltf::Model& m, int index, const std::string& label,
                       const ImportContext& ctx) {
  return accessorAt(m, index, label, ctx).count;
}

}  // namespace sss::gltf
