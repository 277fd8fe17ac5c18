// Starts the real sssd as a child process on a free port and stops it again.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace sss::test {

// sssd's arguments for a test server: the log level, then `extra`.
inline std::vector<std::string> sssdArgs(const std::string& logLevel, std::vector<std::string> extra = {}) {
  std::vector<std::string> args{"--log-level", logLevel};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

class SssdProcess {
 public:
  struct Options {
    std::vector<std::pair<std::string, std::string>> env;  // set in the child only
    std::string stderrPath;  // non-empty: the child's stderr goes to this file
  };
  // Starts SSSD_PATH --port 0 <args> and waits (bounded) for its "listening on" line.
  explicit SssdProcess(std::vector<std::string> args) : SssdProcess(std::move(args), Options{}) {}
  SssdProcess(std::vector<std::string> args, const Options& options);
  ~SssdProcess();  // SIGTERM, bounded wait, then SIGKILL
  SssdProcess(const SssdProcess&) = delete;
  SssdProcess& operator=(const SssdProcess&) = delete;

  bool ok() const { return port_ != 0; }
  const std::string& error() const { return error_; }
  const std::string& firstLine() const { return firstLine_; }
  unsigned short port() const { return port_; }
  pid_t pid() const { return pid_; }

  void signal(int sig);
  // Waits up to `timeout` for the process to exit; its exit code, or nullopt (still running
  // or killed by a signal, which `error()` then describes).
  std::optional<int> waitExit(std::chrono::milliseconds timeout);
  // The exit code once waitExit (or a failed start) has seen the process exit normally.
  std::optional<int> exitCode() const { return exitCode_; }
  // VmRSS of the process in KiB (from /proc/PID/status), 0 if unreadable.
  long rssKiB() const;
  // Open file descriptors (entries of /proc/PID/fd), -1 if unreadable.
  int fdCount() const;

 private:
  pid_t pid_ = -1;
  bool exited_ = false;
  std::optional<int> exitCode_;
  unsigned short port_ = 0;
  std::string firstLine_;
  std::string error_;
};

}  // namespace sss::test
