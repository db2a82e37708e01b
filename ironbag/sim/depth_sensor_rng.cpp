#include "ironbag/sim/depth_sensor_rng.hpp"

#include <cmath>
#include <numbers>

namespace ironbag::sim {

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
