#include "ironbag/sim/variants.hpp"

#include <cmath>
#include <utility>

#include "ironbag/core/error.hpp"
#include "ironbag/core/random.hpp"

namespace ironbag::sim {
namespace {
constexpr std::uint64_t kScaleStream = 0x7363616c65ULL;  // "scale"
constexpr std::uint64_t kAxisStream = 0x61786973ULL;     // "axis" (+ axis index)

// Log-uniform in [1/(1+r), 1+r]: growing and shrinking by the same factor are equally likely.
double log_uniform(double r, double u01) { return std::exp((2.0 * u01 - 1.0) * std::log1p(r)); }
}  // namespace

void ShapeVariation::validate() const {
  if (variants < 1) throw InputError("shape variants must be at least 1");
  if (!(scale >= 0.0 && scale <= 1.0)) throw InputError("variant scale must be in [0, 1]");
  if (!(aspect >= 0.0 && aspect <= 1.0)) throw InputError("variant aspect must be in [0, 1]");
}

std::vector<VariantTransform> draw_variants(const ShapeVariation& v, std::uint64_t seed) {
  v.validate();
  std::vector<VariantTransform> out(static_cast<std::size_t>(v.variants));
  for (std::size_t k = 1; k < out.size(); ++k) {
    const double size = log_uniform(v.scale, uniform01(seed, k, kScaleStream));
    for (int a = 0; a < 3; ++a)
      out[k].scale[a] = size * log_uniform(v.aspect, uniform01(seed, k, kAxisStream + static_cast<std::uint64_t>(a)));
    out[k].mirrored = (k % 2) == 1;
  }
  return out;
}

Mesh apply_variant(const Mesh& placed, const VariantTransform& t) {
  Mesh m = placed;
  const Eigen::Vector3f s(static_cast<float>(t.mirrored ? -t.scale.x() : t.scale.x()), static_cast<float>(t.scale.y()),
                          static_cast<float>(t.scale.z()));
  for (auto& p : m.vertices) p = p.cwiseProduct(s);
  if (t.mirrored)  // a reflection reverses the winding; swapping two corners restores it
    for (auto& tri : m.triangles) std::swap(tri[1], tri[2]);
  return m;
}

}  // namespace ironbag::sim
