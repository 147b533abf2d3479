// Tests of engine/include/sngnn2d/base/: the foundations every layer shares.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <stdexcept>

#include "sngnn2d/base/byte_io.hpp"
#include "sngnn2d/base/check.hpp"
#include "sngnn2d/base/file_io.hpp"
#include "sngnn2d/base/geometry.hpp"
#include "sngnn2d/base/parallel.hpp"
#include "sngnn2d/base/rng.hpp"
#include "temp_dir.hpp"

namespace sngnn2d {
namespace {

bool contains(const char* text, const char* part) {
  return std::string(text).find(part) != std::string::npos;
}

TEST(Rng, Splitmix64MatchesTheReferenceSequence) {
  // First outputs of the reference splitmix64 generator seeded with 1234567 (Vigna's C code).
  SplitMix64 g(1234567);
  EXPECT_EQ(g.next(), 6457827717110365317ULL);
  EXPECT_EQ(g.next(), 3203168211198807973ULL);
  EXPECT_EQ(g.next(), 9817491932198370423ULL);
}

TEST(Rng, SameSeedSameStreamAndStreamsDiffer) {
  Rng a(42), b(42), c(streamSeed(42, 1));
  for (int i = 0; i < 100; ++i) {
    const double x = a.uniform01();
    EXPECT_EQ(x, b.uniform01());
    EXPECT_GE(x, 0.0);
    EXPECT_LT(x, 1.0);
  }
  EXPECT_NE(Rng(42).uniform01(), c.uniform01());
  EXPECT_NE(streamSeed(42, 0), streamSeed(42, 1));
}

TEST(Rng, VariatesHaveTheirDistribution) {
  Rng r(7);
  double sum = 0.0, sum2 = 0.0;
  int counts[3] = {0, 0, 0};
  constexpr int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double v = r.normal(2.0, 0.5);
    sum += v;
    sum2 += v * v;
    ++counts[r.uniformInt(3)];
  }
  const double mean = sum / n;
  EXPECT_NEAR(mean, 2.0, 0.02);
  EXPECT_NEAR(std::sqrt(sum2 / n - mean * mean), 0.5, 0.02);
  for (int c : counts) EXPECT_NEAR(c, n / 3.0, 400.0);
}

TEST(ByteIo, RoundTripIsLittleEndian) {
  ByteWriter w;
  w.u32(0x01020304u);
  w.u64(0x0102030405060708ULL);
  w.f32(1.5f);
  w.str("abc");
  ASSERT_EQ(w.size(), 4u + 8u + 4u + 4u + 3u);
  EXPECT_EQ(w.bytes()[0], 0x04);
  EXPECT_EQ(w.bytes()[4], 0x08);
  ByteReader<> r(w.bytes(), "test");
  EXPECT_EQ(r.u32("a"), 0x01020304u);
  EXPECT_EQ(r.u64("b"), 0x0102030405060708ULL);
  EXPECT_EQ(r.f32("c"), 1.5f);
  EXPECT_EQ(r.str(16, "d"), "abc");
  EXPECT_EQ(r.remaining(), 0u);
}

TEST(ByteIo, ShortReadNamesTheFieldAndThrowsTheCallersType) {
  const std::vector<std::uint8_t> bytes = {1, 2, 3};
  ByteReader<std::invalid_argument> r(bytes, "loadThing");
  try {
    r.u32("tensor count");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(contains(e.what(), "loadThing: truncated while reading tensor count")) << e.what();
    EXPECT_TRUE(contains(e.what(), "needed 4 bytes at offset 0, 3 left")) << e.what();
  }
  // A huge count is refused before anything is allocated.
  EXPECT_THROW(r.f32s(std::uint64_t{1} << 60, "data"), std::invalid_argument);
  ByteWriter w;
  w.str("too long");
  ByteReader<> s(w.bytes(), "x");
  EXPECT_THROW(s.str(3, "name"), std::runtime_error);
}

TEST(ByteIo, Crc32IsZlibs) {
  const char* s = "123456789";
  EXPECT_EQ(crc32(reinterpret_cast<const std::uint8_t*>(s), 9), 0xCBF43926u);
}

TEST(FileIo, AtomicWriteReplacesAndLeavesNoTemporary) {
  const test::TempDir dir("base_file_io");
  const auto path = dir.path() / "f.bin";
  writeFileAtomic(path, std::string_view("first"));
  writeFileAtomic(path, std::string_view("second"));
  const auto bytes = readFileBytes(path);
  EXPECT_EQ(std::string(bytes.begin(), bytes.end()), "second");
  int files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1);
}

TEST(FileIo, FailuresNameThePath) {
  const test::TempDir dir("base_file_io_fail");
  try {
    writeFileAtomic(dir.path() / "no_such_dir" / "f.bin", std::string_view("x"));
    FAIL() << "no throw";
  } catch (const FileError& e) {
    EXPECT_TRUE(contains(e.what(), "no_such_dir")) << e.what();
  }
  EXPECT_THROW(readFileBytes(dir.path() / "missing"), FileError);
  writeFileAtomic(dir.path() / "big", std::string_view("0123456789"));
  EXPECT_THROW(readFileBytes(dir.path() / "big", 4), FileError);
}

TEST(Parallel, RunsEveryTaskOnceAndRethrowsTheLowestFailure) {
  for (int threads : {1, 2, 4}) {
    std::vector<std::atomic<int>> hits(100);
    parallelFor(threads, hits.size(), [&](int worker, std::size_t i) {
      EXPECT_GE(worker, 0);
      EXPECT_LT(worker, threads);
      ++hits[i];
    });
    for (const auto& h : hits) EXPECT_EQ(h.load(), 1);
  }
  for (int threads : {1, 2, 4}) {
    try {
      parallelFor(threads, 50, [](int, std::size_t i) {
        if (i == 7 || i == 30) throw std::runtime_error("task " + std::to_string(i));
      });
      FAIL() << "no throw";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "task 7");
    }
  }
}

TEST(Check, MessagesNameWhereFieldValueAndRequirement) {
  try {
    check::positive(-0.5, "SimulatorConfig", "dt_s");
    FAIL() << "no throw";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "SimulatorConfig: dt_s = -0.5 must be finite and > 0");
  }
  EXPECT_THROW(check::finite(std::nan(""), "w", "f"), ConfigError);
  EXPECT_THROW(check::nonNegative<std::out_of_range>(-1.0, "w", "f"), std::out_of_range);
  EXPECT_NO_THROW(check::inRange(0.5, 0.0, 1.0, "w", "f"));
  EXPECT_THROW(check::inRange(1.5, 0.0, 1.0, "w", "f"), ConfigError);
  EXPECT_EQ(check::num(std::numeric_limits<double>::infinity()), "inf");
}

TEST(Geometry, WrapAngleAndSignedArea) {
  constexpr double pi = std::numbers::pi;
  EXPECT_DOUBLE_EQ(wrapAngle(3.0 * pi), pi);
  EXPECT_DOUBLE_EQ(wrapAngle(-pi), pi);
  EXPECT_NEAR(wrapAngle(2.0 * pi + 0.25), 0.25, 1e-12);
  EXPECT_DOUBLE_EQ(signedArea({{0.0, 0.0}, {2.0, 0.0}, {2.0, 3.0}, {0.0, 3.0}}), 6.0);
  EXPECT_DOUBLE_EQ(signedArea({{0.0, 0.0}, {0.0, 3.0}, {2.0, 3.0}, {2.0, 0.0}}), -6.0);
  EXPECT_EQ(signedArea({{0.0, 0.0}, {1.0, 1.0}}), 0.0);
}

}  // namespace
}  // namespace sngnn2d
