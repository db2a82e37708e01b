#pragma once
// Voxel key -> cell slot, for building one NDT map (ndt_map.cpp). Open addressing with linear
// probing in two flat arrays, sized to the cloud and grown at half load. Written here because
// Debian 12's Boost (1.74) predates boost::unordered_flat_map and std::unordered_map allocates a
// node per cell; a dense grid over the cloud's bounding box costs a cache miss per lookup on
// typical scans (stray points make the box metres wide: hundreds of thousands of voxels for a
// few hundred cells).
#include <cstdint>
#include <vector>

namespace ironbag::detail {

class VoxelTable {
 public:
  static constexpr std::int64_t kEmpty = -1;  ///< packed voxel keys are never negative

  /// Empties the table, with room for about `expected` keys before it grows. When the current
  /// capacity is enough and at most four times what is needed, the table is kept and emptied
  /// entry by entry (only the used ones), not rewritten.
  void reset(std::size_t expected) {
    std::size_t capacity = kMinCapacity;
    while (capacity < 2 * expected && capacity < kMaxInitialCapacity) capacity *= 2;
    if (keys_.size() >= capacity && keys_.size() <= 4 * capacity) {
      for (std::uint32_t i : used_) keys_[i] = kEmpty;
    } else {
      keys_.assign(capacity, kEmpty);
      slots_.resize(capacity);
      shift_ = shift_for(capacity);
    }
    used_.clear();
  }

  /// find() on a snapshot of the table's arrays: a loop that keeps one in locals does not reload
  /// the table's members on every lookup. Valid until the next insert() or reset().
  class View {
   public:
    /// The slot stored for `key`, or -1 when absent.
    std::int32_t find(std::int64_t key) const {
      for (std::size_t i = home(key, shift_);; i = (i + 1) & mask_) {
        if (keys_[i] == key) return slots_[i];
        if (keys_[i] == kEmpty) return -1;
      }
    }

   private:
    friend class VoxelTable;
    View(const std::int64_t* keys, const std::int32_t* slots, std::size_t mask, int shift)
        : keys_(keys), slots_(slots), mask_(mask), shift_(shift) {}
    const std::int64_t* keys_;
    const std::int32_t* slots_;
    std::size_t mask_;
    int shift_;
  };
  View view() const { return View(keys_.data(), slots_.data(), mask(), shift_); }

  /// The slot stored for `key`, or -1 when absent.
  std::int32_t find(std::int64_t key) const { return view().find(key); }

  /// Stores `slot` for a key that is not in the table yet.
  void insert(std::int64_t key, std::int32_t slot) {
    if (2 * (size() + 1) > keys_.size()) grow();
    place(key, slot);
  }

  std::size_t size() const { return used_.size(); }  // one position per stored key

 private:
  static constexpr std::size_t kMinCapacity = 1024;
  static constexpr std::size_t kMaxInitialCapacity = std::size_t{1} << 20;

  std::size_t mask() const { return keys_.size() - 1; }
  // Fibonacci hashing: the key's bits mixed by a multiply, the top bits index the table. (Only the
  // top bits depend on every bit of the key: x sits in the key's bits 42-62.)
  static std::size_t home(std::int64_t key, int shift) {
    return static_cast<std::size_t>((static_cast<std::uint64_t>(key) * 0x9E3779B97F4A7C15ULL) >> shift);
  }
  static int shift_for(std::size_t capacity) {
    int bits = 0;
    while ((std::size_t{1} << bits) < capacity) ++bits;
    return 64 - bits;
  }
  void place(std::int64_t key, std::int32_t slot) {
    std::size_t i = home(key, shift_);
    while (keys_[i] != kEmpty) i = (i + 1) & mask();
    keys_[i] = key;
    slots_[i] = slot;
    used_.push_back(static_cast<std::uint32_t>(i));
  }
  void grow() {
    std::vector<std::int64_t> keys(keys_.size() * 2, kEmpty);
    std::vector<std::int32_t> slots(keys.size());
    keys.swap(keys_);
    slots.swap(slots_);
    shift_ = shift_for(keys_.size());
    used_.clear();
    for (std::size_t i = 0; i < keys.size(); ++i)
      if (keys[i] != kEmpty) place(keys[i], slots[i]);
  }

  std::vector<std::int64_t> keys_;
  std::vector<std::int32_t> slots_;
  std::vector<std::uint32_t> used_;  // positions of the stored keys, to empty them again
  int shift_ = 63;
};

}  // namespace ironbag::detail
