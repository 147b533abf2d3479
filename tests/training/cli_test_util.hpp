// Helpers of the tests that run the `sngnn2d` binary as the scripts call it
// (test_bootstrap_cli.cpp, test_student_cli.cpp): a fresh folder per case and a run of the tool
// with its output in a log; temp_dir.hpp's slurp() reads the log. The including target defines
// SNGNN2D_TOOL, the binary's path.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "temp_dir.hpp"

namespace sngnn2d::test {

/// An empty folder sngnn2d_<suite>_<name>_<pid> in the temporary directory. Not removed by itself:
/// a case removes it when it passes, so a failing one leaves its files to look at.
inline std::filesystem::path freshDir(const std::string& suite, const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      ("sngnn2d_" + suite + "_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// Runs `sngnn2d <args>`, stdout and stderr into `log`; the exit status (-1: it did not exit).
inline int runTool(const std::string& args, const std::filesystem::path& log) {
  const std::string cmd =
      std::string("\"") + SNGNN2D_TOOL + "\" " + args + " > \"" + log.string() + "\" 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace sngnn2d::test
