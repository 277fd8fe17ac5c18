#include "server_options.h"

#include <gtest/gtest.h>

using namespace sss::server;

namespace {
OptionsResult parse(std::vector<std::string> args) { return parseServerOptions(args); }
}  // namespace

TEST(ServerOptions, DefaultsMatchTheIssue) {
  auto r = parse({});
  ASSERT_TRUE(std::holds_alternative<ServerOptions>(r));
  const auto& o = std::get<ServerOptions>(r);
  EXPECT_EQ(o.host, "127.0.0.1");
  EXPECT_EQ(o.port, 8080);
  EXPECT_EQ(o.maxSessions, 4u);
  EXPECT_EQ(o.maxWidth, 1920u);
  EXPECT_EQ(o.maxHeight, 1080u);
  EXPECT_EQ(o.maxFps, 60u);
  EXPECT_EQ(o.stallTimeout, std::chrono::seconds(30));
  EXPECT_FALSE(o.webRoot.empty());  // the repository's web_client/
  EXPECT_FALSE(o.assets);
}

TEST(ServerOptions, ParsesEverything) {
  auto r = parse({"--host", "0.0.0.0", "--port=0", "--assets", "/a", "--web-root", "/w",
                  "--max-sessions", "2", "--max-resolution", "640x360", "--max-fps", "30",
                  "--device", "llvmpipe", "--log-level", "debug", "--stall-timeout", "1.5",
                  "--ws-send-buffer", "0", "--http-queue", "3"});
  ASSERT_TRUE(std::holds_alternative<ServerOptions>(r));
  const auto& o = std::get<ServerOptions>(r);
  EXPECT_EQ(o.host, "0.0.0.0");
  EXPECT_EQ(o.port, 0);
  EXPECT_EQ(*o.assets, "/a");
  EXPECT_EQ(o.webRoot, "/w");
  EXPECT_EQ(o.maxSessions, 2u);
  EXPECT_EQ(o.maxWidth, 640u);
  EXPECT_EQ(o.maxHeight, 360u);
  EXPECT_EQ(o.maxFps, 30u);
  EXPECT_EQ(o.device, "llvmpipe");
  EXPECT_EQ(o.logLevel, LogLevel::Debug);
  EXPECT_EQ(o.stallTimeout, std::chrono::milliseconds(1500));
  EXPECT_EQ(o.wsSendBuffer, 0u);
  EXPECT_EQ(o.httpQueue, 3u);
}

TEST(ServerOptions, ErrorsNameTheOption) {
  struct Case {
    std::vector<std::string> args;
    const char* mentions;
  };
  const Case cases[] = {
      {{"--port", "70000"}, "--port"},
      {{"--port", "abc"}, "--port"},
      {{"--port"}, "needs a value"},
      {{"--max-sessions", "0"}, "--max-sessions"},
      {{"--max-resolution", "big"}, "--max-resolution"},
      {{"--max-resolution", "8x8"}, "--max-resolution"},
      {{"--max-fps", "0"}, "--max-fps"},
      {{"--log-level", "loud"}, "--log-level"},
      {{"--stall-timeout", "-1"}, "--stall-timeout"},
      {{"--frobnicate"}, "unknown option"},
  };
  for (const auto& c : cases) {
    auto r = parse(c.args);
    ASSERT_TRUE(std::holds_alternative<OptionsError>(r)) << c.args[0];
    EXPECT_NE(std::get<OptionsError>(r).message.find(c.mentions), std::string::npos)
        << std::get<OptionsError>(r).message;
  }
}

TEST(ServerOptions, Help) {
  auto r = parse({"--help"});
  ASSERT_TRUE(std::holds_alternative<OptionsHelp>(r));
  EXPECT_NE(std::get<OptionsHelp>(r).text.find("--max-sessions"), std::string::npos);
}

TEST(ServerOptions, Resolution) {
  EXPECT_EQ(parseResolution("1920x1080"), (std::pair<uint32_t, uint32_t>{1920, 1080}));
  EXPECT_FALSE(parseResolution("1920"));
  EXPECT_FALSE(parseResolution("x1080"));
  EXPECT_FALSE(parseResolution("1920x"));
  EXPECT_FALSE(parseResolution("-1x5"));
}
