#pragma once
// The two histograms of every surfel (docs/method.md §2): H1 over (distance bin, angle between
// the normals), H2 over (distance bin, angle between a normal and the line between the means),
// D * A integer counts each (exact, and cheap to increment). A pair counts once in each of the
// four: both surfels' H1 and H2.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "ironbag/iron/detail/pair_kernels.hpp"

namespace ironbag::detail {

class PairHistograms {
 public:
  /// Zero counts for `surfels` surfels of D * A bins.
  void reset(std::size_t surfels, int bins) {
    bins_ = bins;
    h1_.assign(surfels * static_cast<std::size_t>(bins), 0);
    h2_.assign(surfels * static_cast<std::size_t>(bins), 0);
    local1_.resize(kLanes * static_cast<std::size_t>(bins));
    local2_.resize(kLanes * static_cast<std::size_t>(bins));
  }

  /// Counts the `count` pairs of surfel i that a pair kernel wrote (PairBuffers::near_packed and
  /// near_row1). j's rows differ from pair to pair; i's are the same for all, so its counts go to
  /// kLanes interleaved copies first (pair t to copy t % kLanes): consecutive increments then do
  /// not wait for each other's stores.
  void add_pairs(std::size_t i, const int* __restrict packed, const int* __restrict row1, std::size_t count) {
    const std::size_t DA = static_cast<std::size_t>(bins_);
    std::fill(local1_.begin(), local1_.end(), 0);
    std::fill(local2_.begin(), local2_.end(), 0);
    std::int32_t *h1 = h1_.data(), *h2 = h2_.data();
    std::int32_t* lanes1[kLanes];
    std::int32_t* lanes2[kLanes];
    for (std::size_t lane = 0; lane < kLanes; ++lane) {
      lanes1[lane] = local1_.data() + lane * DA;
      lanes2[lane] = local2_.data() + lane * DA;
    }
    auto increment = [&](std::size_t t, std::size_t lane) {
      const int p = packed[t], a1 = p & kPackMask, r1 = row1[t];
      ++lanes1[lane][a1];
      ++lanes2[lane][(p >> kPackBits) & kPackMask];
      ++h1[r1];
      ++h2[r1 - a1 + (p >> (2 * kPackBits))];
    };
    std::size_t t = 0;
    for (; t + kLanes <= count; t += kLanes)  // unrolled by kLanes, so each copy is a fixed pointer
      for (std::size_t lane = 0; lane < kLanes; ++lane) increment(t + lane, lane);
    for (; t < count; ++t) increment(t, 0);
    for (std::size_t lane = 0; lane < kLanes; ++lane)
      for (std::size_t b = 0; b < DA; ++b) {
        h1[i * DA + b] += local1_[lane * DA + b];
        h2[i * DA + b] += local2_[lane * DA + b];
      }
  }

  /// Surfel i's counts, D rows of A.
  const std::int32_t* h1(std::size_t i) const { return h1_.data() + i * static_cast<std::size_t>(bins_); }
  const std::int32_t* h2(std::size_t i) const { return h2_.data() + i * static_cast<std::size_t>(bins_); }

 private:
  static constexpr std::size_t kLanes = 4;
  int bins_ = 0;
  std::vector<std::int32_t> h1_, h2_;          // per surfel D * A counts
  std::vector<std::int32_t> local1_, local2_;  // surfel i's counts, kLanes interleaved copies
};

}  // namespace ironbag::detail
