// The one seedable pseudo-random generator of Vigil (splitmix64): the firmware's joint noise
// and the link impairment draw from it, so the same seed gives the same run.
#pragma once

#include <cstdint>

namespace vigil {

/// splitmix64 (Steele, Lea and Flood, "Fast splittable pseudorandom number generators", 2014):
/// no heap, noexcept, a 64-bit state.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed = 1) noexcept : s_(seed) {}
  std::uint64_t next() noexcept {
    std::uint64_t z = (s_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1): the top 53 bits of next().
  double uniform() noexcept { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

 private:
  std::uint64_t s_;
};

}  // namespace vigil
