#include "model_client.h"

#include <openssl/evp.h>
#include <unistd.h>

#include <algorithm>

namespace sss::test {

namespace fs = std::filesystem;

ModelsDir::ModelsDir(const std::string& name)
    : path(fs::temp_directory_path() / ("sss_models_" + name + "_" + std::to_string(getpid()))) {
  fs::remove_all(path);
  fs::create_directories(path);
}

ModelsDir::~ModelsDir() {
  std::error_code ec;
  fs::remove_all(path, ec);
}

std::vector<std::string> ModelsDir::files() const {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(path, ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind(".tmp-", 0) != 0) out.push_back(n);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string percentEncode(const std::string& text) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : text) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~') {
      out += char(c);
    } else {
      out += '%';
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  return out;
}

HttpResult uploadModel(unsigned short port, const std::string& bytes, const std::string& name,
                       const std::string& contentType) {
  return httpRequest(port, http::verb::post, "/api/models?name=" + percentEncode(name), bytes, contentType, 60s);
}

std::vector<std::string> listedIds(unsigned short port) {
  std::vector<std::string> ids;
  const auto r = httpGet(port, "/api/models");
  if (!r.ok || r.status() != 200) return ids;
  const nlohmann::json listing = r.json();  // kept: a range over r.json()["models"] would dangle
  for (const auto& m : listing["models"]) ids.push_back(m["id"]);
  return ids;
}

std::string sha256Hex(const std::string& bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  EVP_Digest(bytes.data(), bytes.size(), digest, &len, EVP_sha256(), nullptr);
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (unsigned int i = 0; i < len; ++i) {
    out += kHex[digest[i] >> 4];
    out += kHex[digest[i] & 15];
  }
  return out;
}

}  // namespace sss::test
