#pragma once
// Counter-based random numbers: the value for (seed, index, stream) never depends on the order
// or the thread in which values are drawn, so renders are deterministic with any parallelism.
#include <cstdint>

namespace ironbag::sim {

/// splitmix64 finaliser (Steele, Lea & Flood 2014): a well-mixed 64-bit hash.
std::uint64_t mix64(std::uint64_t x);
/// Hash of several values, for deriving seeds (seed of a view from the data set seed, ...).
std::uint64_t hash_combine(std::uint64_t seed, std::uint64_t value);
/// Uniform in (0, 1).
double uniform01(std::uint64_t seed, std::uint64_t index, std::uint64_t stream);
/// Standard normal (Box-Muller on two counter-based uniforms).
double standard_normal(std::uint64_t seed, std::uint64_t index, std::uint64_t stream);

/// Two independent standard normals from one 64-bit hash (Box-Muller, both outputs; 32-bit
/// uniforms, so |values| stay under 6.7): the fast path for per-pixel noise.
struct NormalPair {
  float a, b;
};
NormalPair standard_normal_pair(std::uint64_t seed, std::uint64_t index, std::uint64_t stream);

}  // namespace ironbag::sim
