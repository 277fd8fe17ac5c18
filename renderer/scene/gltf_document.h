// The parse step of a model import: the container (.glb header and chunks, or .gltf text), a
// preflight of the JSON (external URIs, required extensions, buffer view ranges) with messages
// that name the field, then tinygltf's parse with every file and image callback refusing or
// deferring, so nothing outside the bytes is read and no image is decoded here.
#pragma once

#include <tiny_gltf.h>

#include <string>
#include <string_view>
#include <vector>

#include "scene/model_import.h"

namespace sss::gltf {

// Every error of one import starts with the file's name.
class ImportContext {
 public:
  explicit ImportContext(std::string_view name) : name_(name) {}
  [[noreturn]] void invalid(const std::string& what) const;
  [[noreturn]] void unsupported(const std::string& what) const;
  [[noreturn]] void limit(const std::string& what) const;
  const std::string& name() const { return name_; }

 private:
  std::string name_;
};

struct Document {
  tinygltf::Model model;
  std::vector<std::string> extensionsUsed;
  std::vector<std::string> warnings;  // optional extensions that are used but ignored
};

// Parses a .glb (magic "glTF") or a .gltf (JSON text). Throws ModelImportError.
Document parseDocument(std::string_view bytes, const ImportContext& ctx);

// The bytes of a buffer view after checking that it lies inside its buffer.
std::string_view bufferViewBytes(const tinygltf::Model& model, int viewIndex, const std::string& label,
                                 const ImportContext& ctx);

}  // namespace sss::gltf
