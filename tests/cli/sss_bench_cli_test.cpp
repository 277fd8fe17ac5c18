// The sss-bench command as the figures in the docs are taken with it: the paired comparison of
// frames with and without an environment.
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_command.h"

namespace {

using sss::test::CommandResult;

// stdout and stderr together in `out`.
CommandResult runBench(const std::string& args) { return sss::test::runCommand(std::string(SSS_BENCH_BIN) + " " + args, true); }

TEST(SssBenchCli, PairedNeedsAnEnvironmentToCompareWith) {
  for (const std::string args : {"--paired", "--paired --environment none"}) {
    CommandResult r = runBench(args + " --modes separable --no-features --frames 1");
    EXPECT_EQ(r.exitCode, 2) << args << ": " << r.out;
    EXPECT_NE(r.out.find("--paired needs --environment"), std::string::npos) << args << ": " << r.out;
  }
}

TEST(SssBenchCli, PairedReportsEachFramesRatioToTheSameFrameWithoutTheEnvironment) {
  // One measured frame: one pair, whose ratio is exactly the frame's time over its baseline's.
  const std::string common = "--width 160 --height 90 --frames 1 --modes separable --no-features --json --environment venice_sunset";
  CommandResult plain = runBench(common);
  ASSERT_EQ(plain.exitCode, 0) << plain.out;
  EXPECT_FALSE(nlohmann::json::parse(plain.out)["separable"].contains("paired")) << "only asked for";

  CommandResult paired = runBench(common + " --paired");
  ASSERT_EQ(paired.exitCode, 0) << paired.out;
  const auto j = nlohmann::json::parse(paired.out)["separable"];
  const double frame = j["render_ms"]["median"], baseline = j["paired"]["baseline_render_ms"]["median"];
  const double ratio = j["paired"]["ratio"]["median"];
  EXPECT_GT(baseline, 0.0);
  ASSERT_GT(ratio, 0.0);
  EXPECT_NEAR(ratio, frame / baseline, 1e-9 * ratio) << paired.out;
}

}  // namespace
