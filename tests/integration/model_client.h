// Helpers of the model-library integration tests: a temporary models folder, uploads, and
// what the folder holds.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "clients.h"
#include "sssd_process.h"

namespace sss::test {

// A fresh folder under the temp directory, removed with its contents at the end.
struct ModelsDir {
  std::filesystem::path path;
  explicit ModelsDir(const std::string& name);
  ~ModelsDir();
  // Model and summary files (temporary files excluded), sorted.
  std::vector<std::string> files() const;
};

// sssd's arguments for a server on that folder, quiet, plus `extra`.
inline std::vector<std::string> withModels(const ModelsDir& dir, std::vector<std::string> extra = {}) {
  extra.insert(extra.begin(), {"--models", dir.path.string()});
  return sssdArgs("error", std::move(extra));
}

HttpResult uploadModel(unsigned short port, const std::string& bytes, const std::string& name,
                       const std::string& contentType = "model/gltf-binary");
// The ids GET /api/models lists (the built-in head first).
std::vector<std::string> listedIds(unsigned short port);
std::string sha256Hex(const std::string& bytes);
std::string percentEncode(const std::string& text);

}  // namespace sss::test
