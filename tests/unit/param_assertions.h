// gtest assertions on the parameter parser's results, shared by the unit tests of params.h.
#pragma once

#include <optional>

#include <gtest/gtest.h>

#include "params.h"

namespace sss {

// Success when no error came back; otherwise the failure shows the error.
inline ::testing::AssertionResult Accepted(const std::optional<ParamError>& e) {
  if (!e) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "rejected: {" << e->code << ", \"" << e->field << "\", \"" << e->message << "\"}";
}

}  // namespace sss
