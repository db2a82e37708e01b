#include "ironbag/sim/depth_sensor_rng.hpp"

#include <cmath>
#include <numbers>

namespace ironbag::sim {
namespace {
constexpr std::uint64_t kGolden = 0x9E3779B97F4A7C15ULL;  // splitmix64 increment
constexpr double kTwoPow53 = 9007199254740992.0;          // doubles have 53 mantissa bits
}  // namespace

std::uint64_t mix64(std::uint64_t x) {
  x += kGolden;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

std::uint64_t hash_combine(std::uint64_t seed, std::uint64_t value) { return mix64(seed ^ mix64(value)); }

double uniform01(std::uint64_t seed, std::uint64_t index, std::uint64_t stream) {
  const std::uint64_t bits = hash_combine(hash_combine(seed, index), stream) >> 11;
  return (static_cast<double>(bits) + 0.5) / kTwoPow53;
}

double standard_normal(std::uint64_t seed, std::uint64_t index, std::uint64_t stream) {
  const double u1 = uniform01(seed, index, 2 * stream);
  const double u2 = uniform01(seed, index, 2 * stream + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

NormalPair standard_normal_pair(std::uint64_t seed, std::uint64_t index, std::uint64_t stream) {
  constexpr float kTwoPow32 = 4294967296.0F;
  const std::uint64_t bits = hash_combine(seed ^ mix64(stream), index);
  const float u1 = (static_cast<float>(bits >> 32) + 0.5F) / kTwoPow32;
  const float u2 = (static_cast<float>(bits & 0xFFFFFFFFULL) + 0.5F) / kTwoPow32;
  const float r = std::sqrt(-2.0F * std::log(u1));
  const float angle = 2.0F * std::numbers::pi_v<float> * u2;
  return {r * std::cos(angle), r * std::sin(angle)};
}

}  // namespace ironbag::sim
