// Container checks, JSON preflight and the tinygltf parse of a model import (gltf_document.h).
// The preflight exists for the messages: tinygltf would refuse most of these files too, but
// with errors that do not say which buffer or extension is at fault, and it would try to open
// an external URI through the file callbacks (which refuse) before saying anything.
#include "scene/gltf_document.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>

namespace sss::gltf {
namespace {

using nlohmann::json;

// Deepest JSON nesting accepted. Real glTF documents nest about ten levels; tinygltf converts
// "extras" recursively, so a crafted file nesting arrays many thousands deep would overflow the
// stack inside the library. The depth is measured before any parser runs.
constexpr int kMaxJsonDepth = 100;
constexpr uint32_t kChunkJson = 0x4E4F534A;
constexpr uint32_t kChunkBin = 0x004E4942;

// Nesting depth of JSON text (brackets inside strings do not count).
int jsonDepth(std::string_view text) {
  int depth = 0, maxDepth = 0;
  bool inString = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (inString) {
      if (c == '\\') {
        ++i;  // skip the escaped character
      } else if (c == '"') {
        inString = false;
      }
    } else if (c == '"') {
      inString = true;
    } else if (c == '[' || c == '{') {
      maxDepth = std::max(maxDepth, ++depth);
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return maxDepth;
}

uint32_t u32At(std::string_view bytes, size_t at) {
  uint32_t v = 0;
  std::memcpy(&v, bytes.data() + at, 4);
  return v;
}

bool looksLikeJson(std::string_view bytes) {
  for (char c : bytes) {
    if (c == ' ' || c == '\t' || c == '\r' || c == '\n') continue;
    return c == '{';
  }
  return false;
}

std::string printable(std::string_view raw) {
  std::string out;
  for (unsigned char c : raw) out += (c >= 0x20 && c < 0x7f) ? char(c) : '?';
  return out;
}

// The JSON text of a .glb after checking its header and chunk table against the bytes.
std::string_view glbJson(std::string_view bytes, const ImportContext& ctx) {
  if (bytes.size() < 12)
    ctx.invalid("truncated: " + std::to_string(bytes.size()) +
                " bytes is shorter than a glTF binary header (12 bytes)");
  const uint32_t version = u32At(bytes, 4);
  if (version != 2)
    ctx.unsupported("glTF binary version " + std::to_string(version) + " is not supported (2 only)");
  const uint32_t declared = u32At(bytes, 8);
  if (declared > bytes.size())
    ctx.invalid("truncated: the header declares " + std::to_string(declared) + " bytes, only " +
                std::to_string(bytes.size()) + " arrived");
  if (declared < bytes.size())
    ctx.invalid("the header declares " + std::to_string(declared) + " bytes but the file has " +
                std::to_string(bytes.size()));
  if (bytes.size() < 20) ctx.invalid("truncated: no JSON chunk after the header");
  const uint32_t jsonLength = u32At(bytes, 12);
  if (u32At(bytes, 16) != kChunkJson) ctx.invalid("the first chunk is not the JSON chunk");
  if (jsonLength > bytes.size() - 20)
    ctx.invalid("the JSON chunk claims " + std::to_string(jsonLength) + " bytes but only " +
                std::to_string(bytes.size() - 20) + " follow its header");
  const size_t binAt = 20 + size_t(jsonLength);
  if (binAt < bytes.size()) {
    if (bytes.size() - binAt < 8) ctx.invalid("truncated: the second chunk's header is cut off");
    const uint32_t binLength = u32At(bytes, binAt);
    if (u32At(bytes, binAt + 4) != kChunkBin) ctx.invalid("the second chunk is not a BIN chunk");
    if (binLength > bytes.size() - binAt - 8)
      ctx.invalid("the BIN chunk claims " + std::to_string(binLength) + " bytes but only " +
                  std::to_string(bytes.size() - binAt - 8) + " follow its header");
  }
  return bytes.substr(20, jsonLength);
}

uint64_t unsignedMember(const json& object, const char* key, uint64_t fallback) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_number_unsigned()) return fallback;
  return it->get<uint64_t>();
}

// Buffers and images must be embedded: a URI is accepted only as a data: URI.
void checkUris(const json& doc, const char* array, const char* what, const ImportContext& ctx) {
  const auto it = doc.find(array);
  if (it == doc.end() || !it->is_array()) return;
  for (size_t i = 0; i < it->size(); ++i) {
    const json& entry = (*it)[i];
    if (!entry.is_object()) continue;
    const auto uri = entry.find("uri");
    if (uri == entry.end() || !uri->is_string()) continue;
    const std::string text = uri->get<std::string>();
    if (text.rfind("data:", 0) == 0) continue;
    ctx.unsupported(std::string(what) + " " + std::to_string(i) + ": external URI '" +
                    printable(text.substr(0, 80)) +
                    "' refused: buffers and images must be embedded (a .glb, or data: URIs); no "
                    "file or URL is ever opened");
  }
}

// Each buffer view inside its buffer's declared length (tinygltf hands image views to the
// image callback without checking this).
void checkBufferViews(const json& doc, const ImportContext& ctx) {
  const auto views = doc.find("bufferViews");
  if (views == doc.end() || !views->is_array()) return;
  const auto buffers = doc.find("buffers");
  const size_t bufferCount = buffers != doc.end() && buffers->is_array() ? buffers->size() : 0;
  for (size_t i = 0; i < views->size(); ++i) {
    const json& v = (*views)[i];
    if (!v.is_object()) ctx.invalid("bufferView " + std::to_string(i) + " is not an object");
    const uint64_t buffer = unsignedMember(v, "buffer", UINT64_MAX);
    if (buffer >= bufferCount)
      ctx.invalid("bufferView " + std::to_string(i) + ": buffer index out of range (" +
                  std::to_string(bufferCount) + " buffers)");
    const uint64_t length = unsignedMember((*buffers)[buffer], "byteLength", 0);
    const uint64_t offset = unsignedMember(v, "byteOffset", 0);
    const uint64_t size = unsignedMember(v, "byteLength", UINT64_MAX);
    if (offset > length || size > length - offset)
      ctx.invalid("bufferView " + std::to_string(i) + ": bytes " + std::to_string(offset) + "+" +
                  (size == UINT64_MAX ? std::string("?") : std::to_string(size)) +
                  " lie outside buffer " + std::to_string(buffer) + " (" + std::to_string(length) +
                  " bytes)");
  }
}

std::vector<std::string> stringList(const json& doc, const char* key) {
  std::vector<std::string> out;
  const auto it = doc.find(key);
  if (it == doc.end() || !it->is_array()) return out;
  for (const json& e : *it)
    if (e.is_string()) out.push_back(e.get<std::string>());
  return out;
}

// Optional extensions whose absence changes nothing the renderer draws are not worth a warning.
bool silentlyIgnored(std::string_view ext) {
  return ext == "KHR_materials_emissive_strength" || ext == "KHR_materials_ior";
}

// tinygltf (built without Draco) insists that an index accessor has a buffer view, which a
// Draco primitive's has not: such "indices" are dropped from the JSON before tinygltf parses it
// (the indices come from the Draco bitstream). True when the document was changed.
bool dropDracoIndices(json& j) {
  bool changed = false;
  const auto meshes = j.find("meshes");
  if (meshes == j.end() || !meshes->is_array()) return false;
  for (json& mesh : *meshes) {
    if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
    for (json& prim : mesh["primitives"]) {
      if (!prim.is_object() || !prim.contains("extensions") || !prim["extensions"].is_object()) continue;
      if (!prim["extensions"].contains("KHR_draco_mesh_compression") || !prim.contains("indices")) continue;
      prim.erase("indices");
      changed = true;
    }
  }
  return changed;
}

// The document's JSON text when the preflight had to change it.
std::optional<std::string> preflight(std::string_view text, Document& doc, const ImportContext& ctx) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    std::string what = e.what();
    if (const auto end = what.find("] "); what.starts_with('[') && end != std::string::npos)
      what.erase(0, end + 2);
    ctx.invalid("the JSON is not valid: " + printable(what));
  }
  if (!j.is_object()) ctx.invalid("the JSON document is not an object");
  const auto asset = j.find("asset");
  if (asset == j.end() || !asset->is_object() || !asset->contains("version") ||
      !(*asset)["version"].is_string())
    ctx.invalid("asset.version is missing (a glTF document must declare it)");
  const std::string version = (*asset)["version"].get<std::string>();
  if (version.rfind("2.", 0) != 0)
    ctx.unsupported("glTF version '" + printable(version.substr(0, 20)) + "' is not supported (2.x only)");
  for (const std::string& ext : stringList(j, "extensionsRequired"))
    if (!isSupportedRequiredExtension(ext))
      ctx.unsupported("required extension '" + printable(ext) +
                      "' is not supported (supported: KHR_draco_mesh_compression, "
                      "KHR_mesh_quantization)");
  doc.extensionsUsed = stringList(j, "extensionsUsed");
  for (const std::string& ext : doc.extensionsUsed)
    if (!isSupportedRequiredExtension(ext) && !silentlyIgnored(ext))
      doc.warnings.push_back("optional extension '" + printable(ext) + "' is ignored");
  checkUris(j, "buffers", "buffer", ctx);
  checkUris(j, "images", "image", ctx);
  checkBufferViews(j, ctx);
  if (!dropDracoIndices(j)) return std::nullopt;
  return j.dump();
}

// A .glb with `json` as its JSON chunk and the original's chunks after it.
std::string replaceGlbJson(std::string_view glb, std::string json) {
  while (json.size() % 4 != 0) json.push_back(' ');
  const std::string_view rest = glb.substr(20 + size_t(u32At(glb, 12)));
  std::string out;
  out.reserve(20 + json.size() + rest.size());
  auto u32 = [&out](uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
  out += "glTF";
  u32(2);
  u32(uint32_t(20 + json.size() + rest.size()));
  u32(uint32_t(json.size()));
  u32(kChunkJson);
  out += json;
  out += rest;
  return out;
}

// File callbacks that refuse everything: the preflight already refused external URIs, so these
// only run if tinygltf finds a URI the preflight did not (they must never read a file).
bool noFileExists(const std::string&, void*) { return false; }
std::string noExpand(const std::string& path, void*) { return path; }
bool noRead(std::vector<unsigned char>*, std::string* err, const std::string& path, void*) {
  if (err) *err = "external resource '" + path + "' refused";
  return false;
}
bool noWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err = "writing is not supported";
  return false;
}

// Images are decoded later (model_images.cpp) with the limits checked first. An image in a
// buffer view is read from there after its range is checked: tinygltf passes the view's bytes
// without checking them, so they are not touched here. A data: URI's decoded bytes are kept.
bool deferImage(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                const unsigned char* bytes, int size, void*) {
  if (image->bufferView >= 0) return true;
  if (size > 0) image->image.assign(bytes, bytes + size);
  image->as_is = true;
  return true;
}

}  // namespace

void ImportContext::invalid(const std::string& what) const {
  throw ModelImportError(ModelImportError::Kind::Invalid, name_ + ": " + what);
}
void ImportContext::unsupported(const std::string& what) const {
  throw ModelImportError(ModelImportError::Kind::Unsupported, name_ + ": " + what);
}
void ImportContext::limit(const std::string& what) const {
  throw ModelImportError(ModelImportError::Kind::Limit, name_ + ": " + what);
}

Document parseDocument(std::string_view bytes, const ImportContext& ctx) {
  if (bytes.size() > std::numeric_limits<unsigned int>::max())
    ctx.limit("larger than 4 GiB (the glTF binary limit)");
  const bool binary = bytes.size() >= 4 && bytes.substr(0, 4) == "glTF";
  if (!binary && !looksLikeJson(bytes)) {
    if (bytes.size() < 12)
      ctx.invalid("truncated: " + std::to_string(bytes.size()) +
                  " bytes is shorter than a glTF binary header (12 bytes)");
    const std::string magic = printable(bytes.substr(0, std::min<size_t>(4, bytes.size())));
    ctx.invalid("not a glTF file: it starts with '" + magic +
                "' (a .glb starts with 'glTF', a .gltf with '{')");
  }
  const std::string_view text = binary ? glbJson(bytes, ctx) : bytes;
  if (jsonDepth(text) > kMaxJsonDepth)
    ctx.invalid("JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");

  Document doc;
  std::string rewritten;
  if (auto changed = preflight(text, doc, ctx)) {
    rewritten = binary ? replaceGlbJson(bytes, std::move(*changed)) : std::move(*changed);
    bytes = rewritten;
  }

  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&deferImage, nullptr);
  loader.SetFsCallbacks(tinygltf::FsCallbacks{&noFileExists, &noExpand, &noRead, &noWrite, nullptr});
  std::string err, warn;
  bool ok = false;
  try {
    // "" base dir and the refusing callbacks: nothing outside `bytes` is ever read.
    const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
    ok = binary ? loader.LoadBinaryFromMemory(&doc.model, &err, &warn, data,
                                              static_cast<unsigned int>(bytes.size()), "")
                : loader.LoadASCIIFromString(&doc.model, &err, &warn, bytes.data(),
                                             static_cast<unsigned int>(bytes.size()), "");
  } catch (const std::exception& e) {
    // tinygltf's JSON parser may throw on malformed input; report it like any other error.
    ctx.invalid(std::string("not a valid glTF document: ") + e.what());
  }
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
    ctx.invalid("not a valid glTF document: " + printable(err.empty() ? "unknown error" : err));
  }
  return doc;
}

std::string_view bufferViewBytes(const tinygltf::Model& m, int viewIndex, const std::string& label,
                                 const ImportContext& ctx) {
  if (viewIndex < 0 || static_cast<size_t>(viewIndex) >= m.bufferViews.size())
    ctx.invalid(label + ": buffer view " + std::to_string(viewIndex) + " out of range");
  const tinygltf::BufferView& view = m.bufferViews[static_cast<size_t>(viewIndex)];
  if (view.buffer < 0 || static_cast<size_t>(view.buffer) >= m.buffers.size())
    ctx.invalid(label + ": buffer " + std::to_string(view.buffer) + " out of range");
  const auto& data = m.buffers[static_cast<size_t>(view.buffer)].data;
  if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset)
    ctx.invalid(label + ": buffer view " + std::to_string(viewIndex) + " lies outside its buffer");
  return {reinterpret_cast<const char*>(data.data()) + view.byteOffset, view.byteLength};
}

}  // namespace sss::gltf
