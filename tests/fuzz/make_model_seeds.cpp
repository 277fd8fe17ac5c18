// Writes the fuzz_model_import seeds with the test glTF writer (tests/support/glb_writer.h):
// the test scene (textures, materials, node transforms), the same with a Draco sphere, the
// same as a .gltf with data: URIs, and a bare card. Usage: make_model_seeds OUT_DIR.
// .ci/fuzz runs it at each run: no model file is committed.
#include <filesystem>
#include <fstream>
#include <iostream>

#include "glb_writer.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_model_seeds OUT_DIR\n";
    return 2;
  }
  const std::filesystem::path out = argv[1];
  std::filesystem::create_directories(out);
  using namespace sss::test;
  auto write = [&](const char* name, const std::string& bytes) {
    std::ofstream(out / name, std::ios::binary) << bytes;
  };
  TestSceneOptions small;
  small.sphereSegments = 8;
  small.sphereRings = 4;
  small.textureSize = 8;
  write("scene.glb", testSceneGlb(small));
  TestSceneOptions draco = small;
  draco.draco = true;
  write("scene_draco.glb", testSceneGlb(draco));
  write("scene.gltf", testScene(small).gltf());
  GltfBuilder card;
  card.addRootNode({{"mesh", card.addMesh(nlohmann::json::array({card.primitive(sss::test::card(1, 1))}))}});
  write("card.glb", card.glb());
  return 0;
}
