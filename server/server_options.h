// Command-line options of sssd, parsed without exceptions so bad input gets a clear message.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "log.h"

namespace sss::server {

struct ServerOptions {
  std::string host = "127.0.0.1";  // loopback unless asked otherwise
  uint16_t port = 8080;            // 0 = let the kernel pick a free port
  std::optional<std::filesystem::path> assets;  // empty: $SSS_ASSET_DIR, then the repo's .assets/
  std::filesystem::path webRoot;                // empty: the repository's web_client/
  unsigned maxSessions = 4;
  uint32_t maxWidth = 1920;
  uint32_t maxHeight = 1080;
  unsigned maxFps = 60;
  std::string device;  // index or name substring; empty = renderer's choice
  LogLevel logLevel = LogLevel::Info;
  // A WebSocket client whose pending write has not completed for this long is closed.
  std::chrono::milliseconds stallTimeout{30000};
  // SO_SNDBUF of WebSocket connections. Bounding the kernel's queue per client keeps frames
  // from piling up in it (bufferbloat: a slow link would see seconds-old frames) and makes
  // backpressure reach the renderer quickly. 0 = the kernel's autotuning (up to tcp_wmem).
  unsigned wsSendBuffer = 256 * 1024;
  unsigned httpQueue = 8;   // HTTP renders waiting for the renderer before 503
  unsigned ioThreads = 2;   // threads running the io_context
  unsigned encodeThreads = 0;  // 0 = one per core, at least 1
};

struct OptionsHelp {
  std::string text;
};
struct OptionsError {
  std::string message;  // names the option and the rule
};

using OptionsResult = std::variant<ServerOptions, OptionsHelp, OptionsError>;

OptionsResult parseServerOptions(const std::vector<std::string>& args);
std::string serverUsage();

// "1920x1080" -> {1920, 1080}; nullopt when malformed.
std::optional<std::pair<uint32_t, uint32_t>> parseResolution(const std::string& text);

}  // namespace sss::server
