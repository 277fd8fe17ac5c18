// Runs a command line through the shell (see run_command.h).
#include "run_command.h"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace sss::test {

CommandResult runCommand(const std::string& command, bool mergeStderr) {
  static int calls = 0;
  const std::string errFile = (std::filesystem::temp_directory_path() /
                               ("sss_command_err_" + std::to_string(::getpid()) + "_" + std::to_string(++calls)))
                                  .string();
  const std::string cmd = command + (mergeStderr ? " 2>&1" : " 2>" + errFile);
  CommandResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) {
    r.err = "popen failed";
    return r;
  }
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (!mergeStderr) {
    std::ifstream in(errFile);
    r.err.assign(std::istreambuf_iterator<char>(in), {});
    std::filesystem::remove(errFile);
  }
  return r;
}

}  // namespace sss::test
