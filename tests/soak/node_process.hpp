// sngnn2d_node as a child process of the soak test: its output in a log file, its pid for /proc,
// its exit status. The child gets SIGTERM if the soak dies first (PR_SET_PDEATHSIG), so that a
// soak killed by ctest's timeout does not leave a node behind.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace sngnn2d::soak {

/// How a child ended.
struct ExitStatus {
  bool signalled = false;  ///< killed by a signal (a crash, or our SIGKILL)
  int code = 0;            ///< exit code, or the signal number when signalled
  std::string str() const {
    return signalled ? std::string("killed by signal ") + strsignal(code)
                     : "exit code " + std::to_string(code);
  }
};

class NodeProcess {
 public:
  /// Starts `exe args...` with stdout and stderr appended to `log`.
  /// @throws std::runtime_error when fork fails.
  NodeProcess(const std::string& exe, std::vector<std::string> args, std::filesystem::path log)
      : log_(std::move(log)) {
    args.insert(args.begin(), exe);
    const pid_t parent = ::getpid();
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("soak_node: fork failed");
    if (pid_ == 0) {
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (::getppid() != parent) _exit(126);  // the parent died before prctl
      const int fd = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        ::dup2(fd, 1);
        ::dup2(fd, 2);
      }
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      _exit(127);
    }
  }
  ~NodeProcess() {
    if (!poll()) {
      ::kill(pid_, SIGKILL);
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
  }
  NodeProcess(const NodeProcess&) = delete;
  NodeProcess& operator=(const NodeProcess&) = delete;

  int pid() const { return pid_; }

  /// The exit status once the child has ended (reaps it), std::nullopt while it runs.
  std::optional<ExitStatus> poll() {
    std::lock_guard lock(mutex_);
    if (!exit_) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        exit_ = WIFSIGNALED(status) ? ExitStatus{true, WTERMSIG(status)}
                                    : ExitStatus{false, WEXITSTATUS(status)};
      }
    }
    return exit_;
  }

  /// Waits up to `timeout` for the child to end.
  std::optional<ExitStatus> wait(std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (!poll() && std::chrono::steady_clock::now() < end) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return poll();
  }

  void signal(int sig) {
    if (!poll()) ::kill(pid_, sig);
  }

  std::string output() const {
    std::ifstream in(log_);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }

  /// The last `lines` lines of the output.
  std::string tail(std::size_t lines) const {
    const std::string all = output();
    std::size_t pos = all.size();
    for (std::size_t n = 0; n <= lines && pos > 0; ++n) {
      pos = all.rfind('\n', pos - 1);
      if (pos == std::string::npos) return all;
    }
    return all.substr(pos + 1);
  }

  const std::filesystem::path& log() const { return log_; }

 private:
  pid_t pid_ = -1;
  std::filesystem::path log_;
  std::mutex mutex_;
  std::optional<ExitStatus> exit_;
};

}  // namespace sngnn2d::soak
