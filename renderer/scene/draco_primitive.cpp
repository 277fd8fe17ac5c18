// Draco decoding of one glTF primitive (draco_primitive.h), with every id and count checked
// against the glTF accessors before the streams are used.
#include "scene/draco_primitive.h"

#include <draco/compression/decode.h>

#include <cmath>

namespace sss::gltf {
namespace {

struct Stream {
  const char* name;
  int components;
  std::vector<float> PrimitiveArrays::*out;
};

constexpr Stream kStreams[] = {
    {"POSITION", 3, &PrimitiveArrays::positions},
    {"NORMAL", 3, &PrimitiveArrays::normals},
    {"TEXCOORD_0", 2, &PrimitiveArrays::texcoords},
    {"TANGENT", 4, &PrimitiveArrays::tangents},
};

int intMember(const tinygltf::Value& object, const char* key, const std::string& label,
              const ImportContext& ctx) {
  if (!object.Has(key) || !object.Get(key).IsInt())
    ctx.invalid(label + ": " + kDracoExtension + "." + key + " is missing or not an integer");
  return object.Get(key).Get<int>();
}

}  // namespace

PrimitiveArrays decodeDracoPrimitive(const tinygltf::Model& model, const tinygltf::Primitive& prim,
                                     const tinygltf::Value& ext, const std::string& label,
                                     uint64_t maxVertices, const std::string& limitText,
                                     const ImportContext& ctx) {
  if (!ext.IsObject()) ctx.invalid(label + ": " + kDracoExtension + " is not an object");
  const int view = intMember(ext, "bufferView", label, ctx);
  const std::string_view bytes = bufferViewBytes(model, view, label + " (Draco)", ctx);
  if (!ext.Has("attributes") || !ext.Get("attributes").IsObject())
    ctx.invalid(label + ": " + kDracoExtension + ".attributes is missing");
  const tinygltf::Value& ids = ext.Get("attributes");

  // The declared counts bound what the decoder may produce before it runs.
  const auto pos = prim.attributes.find("POSITION");
  if (pos == prim.attributes.end()) ctx.invalid(label + ": primitive has no POSITION");
  const uint64_t declaredVertices = accessorCount(model, pos->second, label + ": POSITION", ctx);
  if (declaredVertices > maxVertices)
    ctx.limit(label + ": " + std::to_string(declaredVertices) + " vertices, more than " + limitText);

  draco::DecoderBuffer buffer;
  buffer.Init(bytes.data(), bytes.size());
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok())
    ctx.invalid(label + ": the Draco bitstream does not decode (" +
                decoded.status().error_msg_string() + ")");
  const std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
  if (!mesh) ctx.invalid(label + ": the Draco bitstream holds no mesh");
  const uint64_t points = mesh->num_points();
  if (points != declaredVertices)
    ctx.invalid(label + ": the Draco mesh has " + std::to_string(points) +
                " vertices, the POSITION accessor declares " + std::to_string(declaredVertices));

  PrimitiveArrays out;
  for (const Stream& s : kStreams) {
    const auto attr = prim.attributes.find(s.name);
    if (attr == prim.attributes.end() || !ids.Has(s.name)) continue;
    if (!ids.Get(s.name).IsInt()) ctx.invalid(label + ": Draco attribute id of " + s.name + " is not an integer");
    const int id = ids.Get(s.name).Get<int>();
    const draco::PointAttribute* a = id >= 0 ? mesh->GetAttributeByUniqueId(uint32_t(id)) : nullptr;
    if (a == nullptr) ctx.invalid(label + ": Draco attribute " + std::to_string(id) + " (" + s.name + ") is not in the bitstream");
    if (a->num_components() < s.components)
      ctx.invalid(label + ": Draco attribute " + s.name + " has " + std::to_string(a->num_components()) +
                  " components, expected " + std::to_string(s.components));
    std::vector<float>& values = out.*(s.out);
    values.resize(size_t(points) * size_t(s.components));
    for (uint32_t i = 0; i < points; ++i) {
      if (!a->ConvertValue<float>(a->mapped_index(draco::PointIndex(i)), int8_t(s.components),
                                  &values[size_t(i) * size_t(s.components)]))
        ctx.invalid(label + ": Draco attribute " + s.name + " cannot be read as float");
    }
    for (float f : values)
      if (!std::isfinite(f)) ctx.invalid(label + ": Draco attribute " + s.name + " is not finite (NaN or infinity)");
  }
  if (out.positions.empty()) ctx.invalid(label + ": the Draco extension does not map POSITION");

  out.indexed = true;
  out.indices.reserve(size_t(mesh->num_faces()) * 3);
  for (uint32_t f = 0; f < mesh->num_faces(); ++f) {
    const draco::Mesh::Face& face = mesh->face(draco::FaceIndex(f));
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = face[k].value();
      if (v >= points) ctx.invalid(label + ": Draco face " + std::to_string(f) + " indexes past the vertex count");
      out.indices.push_back(v);
    }
  }
  return out;
}

}  // namespace sss::gltf
