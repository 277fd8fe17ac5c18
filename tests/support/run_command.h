// Runs a command line through the shell, as the tests of the command-line tools (sss-render,
// sss-converge, sss-load) run them: its exit code and what it printed.
#pragma once

#include <string>

namespace sss::test {

struct CommandResult {
  int exitCode = -1;  // -1: it did not start, or a signal ended it
  std::string out;    // stdout (and stderr, with mergeStderr)
  std::string err;    // stderr, unless merged
};

CommandResult runCommand(const std::string& command, bool mergeStderr = false);

}  // namespace sss::test
