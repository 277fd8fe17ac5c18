// Fuzz target: JSON text -> parseJson -> applyPatch against the schema (proto/params.h), and
// `--set` assignments (addDottedAssignment). Checks, beyond "never crashes":
//   - a rejected patch leaves the parameters exactly as they were (patches are atomic);
//   - every error can be sent to a client (its JSON serialises: valid UTF-8);
//   - an accepted state survives toJson -> applyPatch unchanged.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include <nlohmann/json.hpp>

#include "params.h"

namespace {

void checkSendable(const sss::ParamError& e) {
  // What the server does with an error: a JSON message naming code, field and message.
  (void)nlohmann::json{{"code", e.code}, {"field", e.field}, {"message", e.message}}.dump();
}

void applyAndCheck(const nlohmann::json& patch) {
  sss::RenderParams params;
  params.camera.yaw = 12.5;  // a state that is not the default, so resets are visible
  const sss::RenderParams before = params;
  if (auto err = sss::applyPatch(params, patch)) {
    checkSendable(*err);
    if (!(params == before)) std::abort();  // a failed patch changed the state
    return;
  }
  sss::RenderParams again;
  if (auto err = sss::applyPatch(again, sss::toJson(params))) std::abort();
  if (!(again == params)) std::abort();  // the full state did not round-trip
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  nlohmann::json patch;
  if (auto err = sss::parseJson(text, patch)) {
    checkSendable(*err);
    // Not JSON: read it as the command line's `--set path=value`.
    nlohmann::json assigned = nlohmann::json::object();
    if (auto e = sss::addDottedAssignment(assigned, text)) {
      checkSendable(*e);
      return 0;
    }
    applyAndCheck(assigned);
    return 0;
  }
  applyAndCheck(patch);
  return 0;
}
