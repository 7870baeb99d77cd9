// Seeded pseudo-random numbers for the testbed (sensor noise, dropouts, sweep draws): the
// project's own generator, so that a scenario and a seed give the same numbers on every machine
// with the same libm, in every run and for every thread count. xoshiro256** (Blackman and Vigna)
// seeded through splitmix64; normals by Box-Muller. noexcept, no allocation.
#pragma once

#include <ntrailer/core/types.hpp>

#include <cmath>
#include <cstdint>

namespace ntrailer {

/// splitmix64: one step of the sequence (also a good 64-bit mixing function).
inline constexpr std::uint64_t splitmix64(std::uint64_t& state) noexcept {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// A seed for sub-stream `stream` of `seed` (e.g. one per sensor, one per sweep run), so that
/// switching one noise source on or off does not change the numbers any other one draws.
inline constexpr std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream) noexcept {
  std::uint64_t s = seed ^ (0xd1b54a32d192ed03ULL * (stream + 1));
  splitmix64(s);
  return splitmix64(s);
}

/// xoshiro256**: 256 bits of state, period 2^256 - 1.
class Random {
 public:
  explicit Random(std::uint64_t seed = 0) noexcept { reseed(seed); }
  Random(std::uint64_t seed, std::uint64_t stream) noexcept { reseed(derive_seed(seed, stream)); }

  void reseed(std::uint64_t seed) noexcept {
    std::uint64_t sm = seed;
    for (std::uint64_t& w : s_) w = splitmix64(sm);
    has_spare_ = false;
  }

  /// The next 64 random bits.
  std::uint64_t next() noexcept {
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

  /// Uniform on [0, 1), 53 random bits.
  double uniform() noexcept { return double(next() >> 11) * 0x1.0p-53; }
  /// Uniform on [lo, hi).
  double uniform(double lo, double hi) noexcept { return lo + (hi - lo) * uniform(); }
  /// true with probability p.
  bool bernoulli(double p) noexcept { return uniform() < p; }

  /// Standard normal N(0, 1) by Box-Muller; the second value of each pair is kept for the next
  /// call.
  double normal() noexcept {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - uniform();  // (0, 1]: log is finite
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = Constants<double>::two_pi() * u2;
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }
  /// N(mean, sigma^2); sigma = 0 returns mean without drawing.
  double normal(double mean, double sigma) noexcept {
    return sigma == 0 ? mean : mean + sigma * normal();
  }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) noexcept {
    return (x << k) | (x >> (64 - k));
  }
  std::uint64_t s_[4]{};
  double spare_{0};
  bool has_spare_{false};
};

/// Sub-streams of a scenario's seed, one per noise source.
enum class RandomStream : std::uint64_t {
  vision_noise = 1,
  vision_dropout = 2,
  joint_encoders = 3,
};

}  // namespace ntrailer
