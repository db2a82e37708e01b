#pragma once
// Joining whole clusters of a Clusters labelling (the stacked parts, the fragments): union-find
// over the cluster labels, each group's root its lowest label, then the labels renumbered
// 0..count-1 in the order of each group's lowest old label, so a labelling without joins keeps
// its numbering. Keeps its buffers between uses.
#include <algorithm>
#include <cstddef>
#include <vector>

#include "ironbag/segment/dbscan.hpp"

namespace ironbag {

class ClusterUnion {
 public:
  /// Every one of `count` clusters in a group of its own.
  void reset(int count) {
    parent_.resize(static_cast<std::size_t>(count));
    for (int c = 0; c < count; ++c) parent_[static_cast<std::size_t>(c)] = c;
  }
  int find(int i) {
    while (parent_[static_cast<std::size_t>(i)] != i) {
      parent_[static_cast<std::size_t>(i)] = parent_[static_cast<std::size_t>(parent_[static_cast<std::size_t>(i)])];
      i = parent_[static_cast<std::size_t>(i)];
    }
    return i;
  }
  /// Joins the groups of a and b; false when they were one already.
  bool join(int a, int b) {
    const int ra = find(a), rb = find(b);
    if (ra == rb) return false;
    parent_[static_cast<std::size_t>(std::max(ra, rb))] = std::min(ra, rb);
    return true;
  }
  /// Relabels `clusters` by group (noise stays noise) and sets its count.
  void relabel(Clusters& clusters) {
    const int count = static_cast<int>(parent_.size());
    renumber_.assign(parent_.size(), -1);
    int next = 0;
    for (int c = 0; c < count; ++c) {
      const int root = find(c);
      if (renumber_[static_cast<std::size_t>(root)] < 0) renumber_[static_cast<std::size_t>(root)] = next++;
    }
    for (int& label : clusters.label)
      if (label >= 0) label = renumber_[static_cast<std::size_t>(find(label))];
    clusters.count = next;
  }

 private:
  std::vector<int> parent_, renumber_;
};

}  // namespace ironbag
