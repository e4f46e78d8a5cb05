#pragma once
/// @file
/// The one random-number source of the Ch. 6 realism: xoshiro256** seeded through splitmix64,
/// with its own uniform and normal draws, so a run is bit-for-bit repeatable for a seed on
/// any platform (std::normal_distribution is not: its algorithm is the library's choice).
/// Every sensor and channel draws from its own stream, DeriveSeed(seed, stream), so adding a
/// vehicle or a sensor does not shift the draws of the others.

#include <cmath>
#include <cstdint>

namespace shoal {

/// splitmix64: a bijective mixer, used to expand a seed into a generator state.
constexpr std::uint64_t SplitMix64(std::uint64_t* x) {
  std::uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// The seed of stream `stream` of a run seeded with `seed`.
constexpr std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t x = seed ^ (0xd1b54a32d192ed03ULL * (stream + 1));
  return SplitMix64(&x);
}

/// The one seeding rule of shoal's many-run checks (Monte Carlo, soak): run i of a check seeded
/// with `base_seed` has realism.seed = the top 53 bits of the (i + 1)-th output of splitmix64
/// started at `base_seed` (x_i = base_seed + (i + 1) 0x9e3779b97f4a7c15, mixed). The runs of one
/// base get well-mixed seeds in [0, 2^53), the range of a scenario file's realism.seed, so
/// `shoal simulate <scenario> --set realism.seed=<RunSeed>` replays one. Two bases share seeds,
/// shifted, when they differ by a multiple k of the increment (mod 2^64): RunSeed(b, i) =
/// RunSeed(b - k 0x9e3779b97f4a7c15, i + k); within [0, 2^53] the smallest such k is 987.
constexpr std::uint64_t RunSeed(std::uint64_t base_seed, std::uint64_t i) {
  std::uint64_t x = base_seed + i * 0x9e3779b97f4a7c15ULL;
  return SplitMix64(&x) >> 11;
}

/// xoshiro256** (Blackman and Vigna). Allocation-free, deterministic, copyable.
class Random {
 public:
  explicit Random(std::uint64_t seed = 0) { Seed(seed); }

  void Seed(std::uint64_t seed) {
    std::uint64_t x = seed;
    for (std::uint64_t& word : s_) word = SplitMix64(&x);
    has_spare_ = false;
  }

  std::uint64_t Next() {
    const std::uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }

  /// Uniform on [0, 1), 53 random bits.
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }

  /// True with probability p (p <= 0 never draws true, p >= 1 always; one draw either way).
  bool Bernoulli(double p) { return Uniform() < p; }

  /// Standard normal by the Marsaglia polar method (std::log and std::sqrt only).
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u = 0.0;
    double v = 0.0;
    double s = 0.0;
    do {
      u = 2.0 * Uniform() - 1.0;
      v = 2.0 * Uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double f = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * f;
    has_spare_ = true;
    return u * f;
  }

  /// Normal with standard deviation sigma (sigma = 0 still draws, so streams stay aligned).
  double Normal(double sigma) { return sigma * Normal(); }

 private:
  static constexpr std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

  std::uint64_t s_[4]{};
  double spare_{0.0};
  bool has_spare_{false};
};

}  // namespace shoal
