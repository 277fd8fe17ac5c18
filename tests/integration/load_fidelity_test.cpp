// sss-load --fidelity against the real sssd: the frames it keeps while dragging come back as a
// PSNR against the still of their pose, for JPEG and VP8. The figure must be that of a similar
// picture (the interactive frame is the still's pose at a reduced scale, not its pixels: a frame
// matched with another pose of the orbit, or decoded wrong, falls far below the bound), and it
// must rise with the interactive scale.
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_command.h"
#include "sssd_process.h"

using nlohmann::json;
using sss::test::SssdProcess;
using sss::test::sssdArgs;

namespace {

json runLoad(unsigned short port, const std::string& args) {
  const auto r = sss::test::runCommand(std::string(SSS_LOAD_PATH) + " --url ws://127.0.0.1:" + std::to_string(port) +
                                           "/ws --width 320 --height 180 --seconds 3 --json " + args,
                                       true);
  json j = json::parse(r.out, nullptr, false);
  if (j.is_discarded()) return json{{"output", r.out}};
  j["exit_code"] = r.exitCode;
  return j;
}

}  // namespace

TEST(LoadFidelity, KeptFramesAreComparedWithTheStillOfTheirPose) {
  SssdProcess s(sssdArgs("warn"));
  ASSERT_TRUE(s.ok()) << s.error();
  // Two runs cover both codecs and both kinds of frame: reduced JPEG interactive frames, and
  // full-size VP8 frames (at interactive_scale 1 every frame is a first still).
  const json reduced = runLoad(s.port(), "--fidelity 2 --fidelity-samples 4 --codec jpeg --interactive-scale 0.35");
  const json full = runLoad(s.port(), "--fidelity 2 --fidelity-samples 4 --codec vp8 --interactive-scale 1");
  for (const json* j : {&reduced, &full}) {
    ASSERT_TRUE(j->contains("fidelity")) << j->dump();
    EXPECT_EQ((*j)["exit_code"], 0) << j->dump();
    const json& f = (*j)["fidelity"];
    EXPECT_EQ(f["frames"], 2);
    const double p50 = f["psnr_db"]["p50"].get<double>(), worst = f["psnr_db"]["min"].get<double>();
    EXPECT_GT(worst, 27.0) << "a frame compared with a still of another pose, or not decoded right: " << j->dump();
    EXPECT_LT(p50, 60.0) << "a frame of the drag cannot equal the refined still: " << j->dump();
  }
  EXPECT_EQ(reduced["fidelity"]["frame_size"], "112x63");
  EXPECT_EQ(full["fidelity"]["frame_size"], "320x180");
  // Full-size frames are closer to the still than reduced ones: the figure sees the picture,
  // not only the pose.
  EXPECT_GT(full["fidelity"]["psnr_db"]["p50"].get<double>(), reduced["fidelity"]["psnr_db"]["p50"].get<double>() + 1.0);
}
