#pragma once
// The feature vector of the linear classifier (classify/linear.hpp), before standardisation:
// the Hellinger map of the signature (sqrt of its K values), then the shape features
// (bag/shape.hpp) when config.shape.enabled.
#include "ironbag/core/config.hpp"
#include "ironbag/core/types.hpp"

namespace ironbag {

/// Length of the vector: K, plus ShapeFeatures::size(config.shape) with shape features.
int linear_feature_count(const Config& config);

/// Writes the vector of one scan into `out` (linear_feature_count values). `shape` is ignored
/// without shape features.
void assemble_features(const Eigen::Ref<const VectorXf>& signature, const Eigen::Ref<const VectorXf>& shape,
                       const Config& config, Eigen::Ref<VectorXf> out);

}  // namespace ironbag
