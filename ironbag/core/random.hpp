#pragma once
// Counter-based random numbers: the value for (seed, index, stream) never depends on the order or
// the thread in which values are drawn, so every random choice of training, segmentation and
// rendering is deterministic with any parallelism.
#include <cstdint>

namespace ironbag {

/// splitmix64's finaliser (Steele, Lea & Flood 2014): a well-mixed 64-bit hash.
inline std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// Hash of a seed and a value, for deriving seeds (a view's from the data set's, ...).
inline std::uint64_t hash_combine(std::uint64_t seed, std::uint64_t value) { return mix64(seed ^ mix64(value)); }

/// Uniform in (0, 1): 53 random bits, centred in their interval.
inline double uniform01(std::uint64_t seed, std::uint64_t index, std::uint64_t stream) {
  constexpr double kTwoPow53 = 9007199254740992.0;  // doubles have 53 mantissa bits
  const std::uint64_t bits = hash_combine(hash_combine(seed, index), stream) >> 11;
  return (static_cast<double>(bits) + 0.5) / kTwoPow53;
}

}  // namespace ironbag
