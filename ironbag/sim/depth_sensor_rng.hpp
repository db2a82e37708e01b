#pragma once
// The sensor's normal draws over the counter-based uniforms of core/random.hpp: the value for
// (seed, index, stream) never depends on the order or the thread in which values are drawn.
#include <cstdint>

#include "ironbag/core/random.hpp"  // mix64, hash_combine, uniform01

namespace ironbag::sim {

/// Standard normal (Box-Muller on two counter-based uniforms).
double standard_normal(std::uint64_t seed, std::uint64_t index, std::uint64_t stream);

/// Two independent standard normals from one 64-bit hash (Box-Muller, both outputs; 32-bit
/// uniforms, so |values| stay under 6.7): the fast path for per-pixel noise.
struct NormalPair {
  float a, b;
};
NormalPair standard_normal_pair(std::uint64_t seed, std::uint64_t index, std::uint64_t stream);

}  // namespace ironbag::sim
