#pragma once
// Parallel loops whose results never depend on the thread count: work is cut into fixed
// blocks, each block writes its own slot, and slots are combined in block order.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstddef>

#include "ironbag/core/random.hpp"  // mix64, for per-index random decisions

namespace ironbag {

/// Number of blocks of `block` items that cover `n` items.
inline std::size_t block_count(std::size_t n, std::size_t block) { return (n + block - 1) / block; }

/// Calls fn(block_index, begin, end) for every fixed block of [0, n), in parallel.
template <typename Fn>
void for_each_block(std::size_t n, std::size_t block, Fn&& fn) {
  const std::size_t blocks = block_count(n, block);
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, blocks, 1),
      [&](const tbb::blocked_range<std::size_t>& range) {
        for (std::size_t b = range.begin(); b != range.end(); ++b) {
          fn(b, b * block, std::min(n, (b + 1) * block));
        }
      },
      tbb::simple_partitioner());
}

/// Runs fn inside an arena of `threads` threads (0 = all cores).
template <typename Fn>
auto with_threads(int threads, Fn&& fn) {
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  return arena.execute(fn);
}

}  // namespace ironbag
