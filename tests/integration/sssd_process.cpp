#include "sssd_process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <thread>

namespace sss::test {

SssdProcess::SssdProcess(std::vector<std::string> args, const Options& options) {
  int out[2];
  if (pipe(out) != 0) {
    error_ = "pipe failed";
    return;
  }
  std::vector<std::string> argv = {SSSD_PATH, "--port", "0"};
  argv.insert(argv.end(), args.begin(), args.end());
  pid_ = fork();
  if (pid_ == 0) {
    dup2(out[1], STDOUT_FILENO);
    for (const auto& [name, value] : options.env) setenv(name.c_str(), value.c_str(), 1);
    if (!options.stderrPath.empty()) {
      int err = open(options.stderrPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (err >= 0) {
        dup2(err, STDERR_FILENO);
        close(err);
      }
    }
    close(out[0]);
    close(out[1]);
    std::vector<char*> cargv;
    for (auto& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    execv(cargv[0], cargv.data());
    _exit(127);
  }
  close(out[1]);
  // Renderer creation (assets, pipelines, validation layer) takes a few seconds on lavapipe.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  std::string buf;
  while (buf.find('\n') == std::string::npos && std::chrono::steady_clock::now() < deadline) {
    pollfd p{out[0], POLLIN, 0};
    if (poll(&p, 1, 200) <= 0) continue;
    char c[256];
    ssize_t n = read(out[0], c, sizeof c);
    if (n <= 0) break;  // exited before printing
    buf.append(c, static_cast<size_t>(n));
  }
  close(out[0]);  // sssd prints exactly one line; nothing else is written to stdout
  firstLine_ = buf.substr(0, buf.find('\n'));
  std::smatch m;
  // 0.0.0.0: tests of the non-loopback defaults bind every address and still connect to 127.0.0.1.
  static const std::regex re(R"(^sssd listening on https?://(?:127\.0\.0\.1|0\.0\.0\.0):(\d+)/$)");
  if (std::regex_match(firstLine_, m, re)) {
    port_ = static_cast<unsigned short>(std::stoi(m[1]));
  } else {
    error_ = "sssd did not print its listening line (got '" + firstLine_ + "')";
    auto code = waitExit(std::chrono::milliseconds(2000));
    if (code) error_ += ", exit code " + std::to_string(*code);
  }
}

SssdProcess::~SssdProcess() {
  if (pid_ <= 0 || exited_) return;
  kill(pid_, SIGTERM);
  auto code = waitExit(std::chrono::seconds(15));
  if (!exited_) {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    ADD_FAILURE() << "sssd did not exit within 15 s of SIGTERM";
    return;
  }
  // SIGTERM is a graceful shutdown that exits 0. Anything else is a failure of the suite: in a
  // sanitizer build (.ci/sanitizers) this is where a report at exit (LSan's leaks) shows.
  if (!code || *code != 0) {
    ADD_FAILURE() << "sssd did not exit 0 after SIGTERM: "
                  << (code ? "exit code " + std::to_string(*code) : error_);
  }
}

void SssdProcess::signal(int sig) {
  if (pid_ > 0 && !exited_) kill(pid_, sig);
}

std::optional<int> SssdProcess::waitExit(std::chrono::milliseconds timeout) {
  if (pid_ <= 0) return std::nullopt;
  if (exited_) return exitCode_;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    int status = 0;
    pid_t r = waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      exited_ = true;
      if (WIFEXITED(status)) return exitCode_ = WEXITSTATUS(status);
      error_ = "sssd was killed by signal " + std::to_string(WTERMSIG(status));
      return std::nullopt;
    }
    if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));  // polling waitpid
  }
}

int SssdProcess::fdCount() const {
  std::error_code ec;
  int n = 0;
  for (auto it = std::filesystem::directory_iterator("/proc/" + std::to_string(pid_) + "/fd", ec);
       !ec && it != std::filesystem::directory_iterator(); it.increment(ec))
    ++n;
  return ec ? -1 : n;
}

long SssdProcess::rssKiB() const {
  std::ifstream in("/proc/" + std::to_string(pid_) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return 0;
}

}  // namespace sss::test
