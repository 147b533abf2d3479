// Deterministic random numbers, the same bit for bit with every standard library and machine.
//
// std::mt19937_64 is fully specified by the C++ standard, but std::uniform_real_distribution and
// std::normal_distribution are not, so Rng draws its own variates from the engine's raw output
// (53-bit uniforms, Box-Muller normals). Seeds of sub-streams are derived with splitmix64.
// This is the one copy: the simulator, the scenario generator and model initialisation use it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace sngnn2d {

/// splitmix64 finaliser: a well-mixed 64-bit hash of x (Steele, Lea, Flood 2014).
constexpr std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

/// Seed of sub-stream `stream` of `seed`: streams of one seed are independent of each other.
constexpr std::uint64_t streamSeed(std::uint64_t seed, std::uint64_t stream) {
  return splitmix64(splitmix64(seed) ^ (0xD1B54A32D192ED03ULL * (stream + 1)));
}

/// The splitmix64 generator itself: a 64-bit counter hashed by splitmix64. Small and fast; used
/// where a stream of raw 64-bit values is all that is needed (model weight initialisation).
class SplitMix64 {
 public:
  explicit constexpr SplitMix64(std::uint64_t seed) : state_(seed) {}
  /// The next raw 64-bit value.
  constexpr std::uint64_t next() {
    const std::uint64_t x = state_;
    state_ += 0x9E3779B97F4A7C15ULL;
    return splitmix64(x);
  }
  /// Uniform in [0, 1) with 53 random bits.
  constexpr double uniform01() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

 private:
  std::uint64_t state_;
};

/// Deterministic variates on std::mt19937_64. Copyable (the state is copied).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  /// Uniform in [0, 1) with 53 random bits.
  double uniform01() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }
  /// Uniform integer in {0, ..., n - 1}; n >= 1 and small against 2^53.
  int uniformInt(int n) { return std::min(n - 1, static_cast<int>(uniform01() * n)); }
  /// True with probability p.
  bool bernoulli(double p) { return uniform01() < p; }
  /// Normal variate (Box-Muller, one per call: the sine half is discarded, which keeps the stream
  /// a plain function of the number of calls).
  double normal(double mean, double sd) {
    const double u1 = 1.0 - uniform01();  // (0, 1]: the log is finite
    const double u2 = uniform01();
    return mean + sd * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
  /// The underlying engine (to save and restore its state, or for std::shuffle).
  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
};

}  // namespace sngnn2d
