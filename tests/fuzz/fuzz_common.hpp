// What the fuzz targets of tests/fuzz share: the libFuzzer entry point, the seed generator each
// target defines for replay_main's --make-seeds, checks that abort (so libFuzzer and the replay
// ctests report them: an exception could be caught by accident, abort() cannot) and a small
// little-endian byte reader and writer (FuzzedDataProvider is clang-only; the targets must also
// build with g++ -Wall -Wextra -Wpedantic -Werror).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <typeinfo>
#include <vector>

/// The libFuzzer entry point every target defines. Returns 0 (libFuzzer reserves other values).
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace sngnn2d::fuzz {

using Bytes = std::vector<std::uint8_t>;

/// Writes the target's seed corpus into `dir` (which exists); returns the number of files.
/// Deterministic: the same files every run (tests/fuzz/README.md, "Seeds").
int makeSeeds(const std::filesystem::path& dir);

/// Prints "<file>:<line>: fuzz check failed: <what>" and aborts.
[[noreturn]] inline void fail(const char* file, int line, const std::string& what) {
  std::fprintf(stderr, "%s:%d: fuzz check failed: %s\n", file, line, what.c_str());
  std::fflush(stderr);
  std::abort();
}

/// An exception of a type the code under test does not document: report it and abort.
[[noreturn]] inline void failUnexpected(const char* file, int line, const char* where,
                                        const std::exception& e) {
  fail(file, line,
       std::string(where) + " threw an undocumented " + typeid(e).name() + ": " + e.what());
}

/// With SNGNN2D_FUZZ_VERBOSE set (non-empty), targets print what each input led to (the error it
/// was rejected with, or what ran): for triage and for checking that a seed does what it says.
inline bool verbose() {
  static const bool on = [] {
    const char* v = std::getenv("SNGNN2D_FUZZ_VERBOSE");
    return v != nullptr && *v != '\0';
  }();
  return on;
}
inline void note(const std::string& what) {
  if (verbose()) std::fprintf(stderr, "  %s\n", what.c_str());
}

/// Writes one seed file. @throws std::runtime_error when it cannot be written.
inline void writeSeed(const std::filesystem::path& dir, const std::string& name,
                      const Bytes& bytes) {
  std::ofstream out(dir / name, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("writeSeed: cannot write " + (dir / name).string());
}
inline void writeSeed(const std::filesystem::path& dir, const std::string& name,
                      const std::string& text) {
  writeSeed(dir, name, Bytes(text.begin(), text.end()));
}

/// Reads fuzz bytes front to back. Past the end every read yields zeros, so any byte string
/// decodes to something (libFuzzer mutates lengths freely).
class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  bool empty() const { return pos_ >= size_; }
  std::size_t remaining() const { return empty() ? 0 : size_ - pos_; }

  std::uint8_t u8() { return pos_ < size_ ? data_[pos_++] : 0; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(u8() | (u8() << 8)); }
  std::uint32_t u32() {
    std::uint32_t v = 0;
    for (int k = 0; k < 4; ++k) v |= static_cast<std::uint32_t>(u8()) << (8 * k);
    return v;
  }
  std::uint64_t u64() {
    std::uint64_t v = 0;
    for (int k = 0; k < 8; ++k) v |= static_cast<std::uint64_t>(u8()) << (8 * k);
    return v;
  }
  std::int32_t i32() {
    const std::uint32_t v = u32();
    std::int32_t out;
    std::memcpy(&out, &v, sizeof out);
    return out;
  }
  /// Any double, NaNs, infinities and subnormals included (8 bytes, IEEE bits).
  double rawDouble() {
    const std::uint64_t bits = u64();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  /// In [0, 1] with 1/65535 resolution (2 bytes); exactly 0 and 1 are reachable.
  double unit() { return u16() / 65535.0; }
  /// In [0, n] (one byte when n < 256, two otherwise).
  std::size_t upTo(std::size_t n) {
    const std::size_t v = n < 256 ? u8() : u16();
    return v % (n + 1);
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

/// The inverse of ByteReader, for seed generators.
class ByteWriter {
 public:
  void u8(std::uint8_t v) { bytes_.push_back(v); }
  void u16(std::uint16_t v) {
    u8(static_cast<std::uint8_t>(v));
    u8(static_cast<std::uint8_t>(v >> 8));
  }
  void u32(std::uint32_t v) {
    for (int k = 0; k < 4; ++k) u8(static_cast<std::uint8_t>(v >> (8 * k)));
  }
  void u64(std::uint64_t v) {
    for (int k = 0; k < 8; ++k) u8(static_cast<std::uint8_t>(v >> (8 * k)));
  }
  void i32(std::int32_t v) {
    std::uint32_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    u32(bits);
  }
  void rawDouble(double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    u64(bits);
  }
  const Bytes& bytes() const { return bytes_; }

 private:
  Bytes bytes_;
};

}  // namespace sngnn2d::fuzz

/// Aborts with the condition's text and `what` (a std::string expression) when `cond` is false.
#define SNGNN2D_FUZZ_CHECK(cond, what)                                                          \
  do {                                                                                          \
    if (!(cond)) ::sngnn2d::fuzz::fail(__FILE__, __LINE__, std::string(#cond) + ": " + (what)); \
  } while (false)
