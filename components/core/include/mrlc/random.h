// Seeded random streams, bit-reproducible across compilers and standard libraries.
//
// std::uniform_real_distribution and std::normal_distribution are implementation-defined, so the same seed
// could give different runs on another toolchain; these are written out. Each source of randomness (the
// surface height, sigma_k, d_k, each force-noise stage) draws from its own stream, derived from
// (seed, stream id, trial), so a component that owns one source reproduces exactly what the in-process
// runner draws, whatever the others do.
#pragma once

#include <cmath>
#include <cstdint>

namespace mrlc {

/// Stream ids: one per source of randomness. Stable numbers: changing one changes recorded runs.
enum class Stream : std::uint64_t {
  kSurfaceHeight = 1,
  kInitialState = 2,
  kFluctuation = 3,
  kForceNoise = 4,  ///< + stage index
};

/// xoshiro256** (Blackman & Vigna), seeded through splitmix64.
class Random {
 public:
  explicit Random(std::uint64_t seed = 0) { reseed(seed); }

  /// The stream for one source of randomness in one trial.
  static Random for_trial(std::uint64_t seed, Stream stream, std::uint64_t trial, std::uint64_t sub = 0) {
    return Random(seed ^ (0x9E3779B97F4A7C15ull * (static_cast<std::uint64_t>(stream) + 16 * sub + 1)) ^
                  (0xD1B54A32D192ED03ull * (trial + 1)));
  }

  void reseed(std::uint64_t seed) {
    std::uint64_t z = seed;
    for (auto& word : s_) word = splitmix64(z);
    has_spare_normal_ = false;
  }

  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// Uniform in [0, 1), 53 random bits.
  double uniform01() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Uniform in [-1, 1).
  double symmetric() { return 2.0 * uniform01() - 1.0; }
  /// Standard normal, Box-Muller (both values of a pair are used).
  double normal() {
    if (has_spare_normal_) {
      has_spare_normal_ = false;
      return spare_normal_;
    }
    const double u1 = 1.0 - uniform01();  // (0, 1]
    const double u2 = uniform01();
    const double radius = std::sqrt(-2.0 * std::log(u1));
    const double angle = 2.0 * 3.14159265358979323846 * u2;
    spare_normal_ = radius * std::sin(angle);
    has_spare_normal_ = true;
    return radius * std::cos(angle);
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  static std::uint64_t splitmix64(std::uint64_t& state) {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }

  std::uint64_t s_[4]{};
  double spare_normal_ = 0.0;
  bool has_spare_normal_ = false;
};

}  // namespace mrlc
