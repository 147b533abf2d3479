// Replays fuzz inputs through a target's LLVMFuzzerTestOneInput without libFuzzer, so that every
// committed corpus runs as a ctest in the normal build (any compiler, any sanitizer):
//
//   fuzz_<target>_replay FILE_OR_DIR...      run every file (folders: every regular file inside,
//                                            recursively, in name order)
//   fuzz_<target>_replay --make-seeds DIR    write the target's seed corpus into DIR
//
// A failing input aborts the process (the targets abort on a failed check, sanitizers on what they
// find). Exit status: 0 all inputs ran, 1 an input could not be read, 2 bad usage or no input at
// all (a corpus that went missing must not pass).
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz_common.hpp"

namespace fs = std::filesystem;

namespace {

int usage(const char* argv0) {
  std::fprintf(stderr,
               "usage: %s FILE_OR_DIR...      replay every input through the fuzz target\n"
               "       %s --make-seeds DIR    write the target's seed corpus into DIR\n",
               argv0, argv0);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage(argv[0]);
  const std::string first = argv[1];
  if (first == "--help" || first == "-h") {
    usage(argv[0]);
    return 0;
  }
  if (first == "--make-seeds") {
    if (argc != 3) return usage(argv[0]);
    try {
      fs::create_directories(argv[2]);
      const int n = sngnn2d::fuzz::makeSeeds(argv[2]);
      std::printf("wrote %d seeds into %s\n", n, argv[2]);
      return 0;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
      return 1;
    }
  }

  std::vector<fs::path> inputs;
  for (int k = 1; k < argc; ++k) {
    const fs::path arg = argv[k];
    std::error_code ec;
    if (fs::is_directory(arg, ec)) {
      for (const auto& entry : fs::recursive_directory_iterator(arg)) {
        if (entry.is_regular_file()) inputs.push_back(entry.path());
      }
    } else if (fs::is_regular_file(arg, ec)) {
      inputs.push_back(arg);
    } else {
      std::fprintf(stderr, "%s: %s is neither a file nor a folder\n", argv[0], argv[k]);
      return 2;
    }
  }
  std::sort(inputs.begin(), inputs.end());
  if (inputs.empty()) {
    std::fprintf(stderr, "%s: no input files\n", argv[0]);
    return 2;
  }

  double slowest_ms = 0.0;
  fs::path slowest;
  for (const fs::path& path : inputs) {
    std::ifstream in(path, std::ios::binary);
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                          std::istreambuf_iterator<char>());
    if (!in.eof() && !in) {
      std::fprintf(stderr, "%s: cannot read %s\n", argv[0], path.c_str());
      return 1;
    }
    std::fprintf(stderr, "replay %s (%zu bytes)\n", path.c_str(), bytes.size());
    const auto t0 = std::chrono::steady_clock::now();
    // libFuzzer hands over a buffer of exactly `size` bytes; a copy keeps overreads visible to
    // AddressSanitizer even for an empty input.
    const std::vector<std::uint8_t> copy = bytes;
    LLVMFuzzerTestOneInput(copy.data(), copy.size());
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (ms > slowest_ms) {
      slowest_ms = ms;
      slowest = path;
    }
  }
  std::printf("replayed %zu inputs; slowest %.1f ms (%s)\n", inputs.size(), slowest_ms,
              slowest.c_str());
  return 0;
}
