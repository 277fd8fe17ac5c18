// The asset hashes live twice by necessity — renderer/scene/assets.sha256 for the shell set-up
// (sha256sum -c) and requiredAssets() for the renderer's start-up check; this pins them together.
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "scene/assets.h"

TEST(AssetList, SetupHashFileMatchesTheRendererList) {
  std::ifstream in(std::string(SSS_SOURCE_DIR) + "/renderer/scene/assets.sha256");
  ASSERT_TRUE(in) << "renderer/scene/assets.sha256 is missing";
  std::map<std::string, std::string> fromFile;
  std::string hash, path;
  while (in >> hash >> path) fromFile[path] = hash;
  ASSERT_EQ(fromFile.size(), sss::requiredAssets().size());
  for (const auto& a : sss::requiredAssets()) {
    auto it = fromFile.find(std::string(a.relativePath));
    ASSERT_NE(it, fromFile.end()) << a.relativePath << " is not in assets.sha256";
    EXPECT_EQ(it->second, a.sha256) << a.relativePath;
  }
}
