#include "ironbag/classify/features.hpp"

#include <algorithm>
#include <cmath>

#include "ironbag/bag/shape.hpp"
#include "ironbag/core/error.hpp"

namespace ironbag {

int linear_feature_count(const Config& config) {
  return config.codebook.words + (config.shape.enabled ? ShapeFeatures::size(config.shape) : 0);
}

void assemble_features(const Eigen::Ref<const VectorXf>& signature, const Eigen::Ref<const VectorXf>& shape,
                       const Config& config, Eigen::Ref<VectorXf> out) {
  const Eigen::Index k = config.codebook.words;
  if (signature.size() != k || out.size() != linear_feature_count(config) ||
      (config.shape.enabled && shape.size() != ShapeFeatures::size(config.shape)))
    throw InputError("assemble_features: sizes do not match the config");
  for (Eigen::Index j = 0; j < k; ++j) out(j) = std::sqrt(std::max(signature(j), 0.0f));
  if (config.shape.enabled) out.tail(shape.size()) = shape;
}

}  // namespace ironbag
