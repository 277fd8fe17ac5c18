// What every connection needs to reach: one per process, built in main() and outliving every
// session (main destroys the io_context, and with it all sessions, before this).
#pragma once

#include <atomic>
#include <chrono>

#include "connection_limiter.h"
#include "metrics.h"
#include "model_import_service.h"
#include "protocol.h"
#include "render_service.h"
#include "request_handler.h"
#include "server_options.h"
#include "session_registry.h"
#include "share_hub.h"

namespace boost::asio::ssl {
class context;
}

namespace sss::server {

struct ServerContext {
  ServerOptions options;
  Metrics& metrics;
  SessionRegistry& registry;
  RenderService& render;
  HandlerEnv http;
  ProtocolLimits protocol;
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
  // HTTP requests between "read" and "response written": shutdown waits for them.
  std::atomic<int> httpInFlight{0};
  std::atomic<bool> stopping{false};
  ConnectionLimiter* connections = nullptr;  // --max-connections-per-ip; null = no limit
  boost::asio::ssl::context* tls = nullptr;  // --tls-cert: every connection is TLS; null = plain
  // Shared sessions (docs/review.md): watch tokens, and the viewers (--max-viewers); null =
  // no sharing (a viewer is refused, a share request answered with an error).
  ShareHub* shares = nullptr;
  SessionRegistry* viewers = nullptr;
  ModelImportService* imports = nullptr;     // uploads (POST /api/models); null = refused

  // Seconds on the server clock: drives params.time for the animated light.
  double clockSeconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  }
};

}  // namespace sss::server
