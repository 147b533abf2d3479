// A child process for tests (sngnn2d_node by default), its output in a temporary file.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "dds_test_util.hpp"

namespace sngnn2d::test {

// A child process (sngnn2d_node by default) with its stdout and stderr in a file.
class Process {
 public:
  explicit Process(std::vector<std::string> args, std::string exe = SNGNN2D_NODE_EXE) {
    log_ = std::filesystem::temp_directory_path() /
           ("sngnn2d_node_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    args.insert(args.begin(), std::move(exe));
    pid_ = fork();
    if (pid_ == 0) {
      const int fd = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, 1);
      dup2(fd, 2);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
  }
  ~Process() {
    if (pid_ > 0 && !exited_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    std::error_code ec;
    std::filesystem::remove(log_, ec);
  }

  /// Exit code, or -1 when it did not exit within the timeout (-2 when killed by a signal).
  int wait(std::chrono::milliseconds timeout = 20s) {
    int status = 0;
    const bool done = waitUntil([&] { return waitpid(pid_, &status, WNOHANG) == pid_; }, timeout);
    if (!done) return -1;
    exited_ = true;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -2;
  }
  void signal(int sig) { kill(pid_, sig); }
  pid_t pid() const { return pid_; }
  /// Waits until the output contains `text`.
  bool waitForOutput(const std::string& text, std::chrono::milliseconds timeout = 20s) const {
    return waitUntil([&] { return output().find(text) != std::string::npos; }, timeout);
  }
  std::string output() const {
    std::ifstream in(log_);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }

 private:
  static inline int counter_ = 0;
  pid_t pid_ = -1;
  bool exited_ = false;
  std::filesystem::path log_;
};

}  // namespace sngnn2d::test
