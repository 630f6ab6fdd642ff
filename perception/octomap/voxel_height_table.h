#pragma once
/// VoxelHeightTable: the lowest and highest measured point height per voxel key, in one flat
/// open-addressing table (linear probing, load ≤ 1/2).
///
/// ObstacleMapper looks a voxel up for every occupied leaf it extracts, ~10⁵ per update over a
/// map of ~10⁶ voxels. std::unordered_map spends two or three dependent cache misses per
/// lookup (bucket array, node, chain); here a lookup probes a contiguous array, and the voxels of
/// one 16³ block sit near each other in it, so a walk in octree order stays in cache.
#include <cstdint>
#include <utility>
#include <vector>

namespace rover::perception {

class VoxelHeightTable {
 public:
  /// Widens the key's range to include [lo, hi] (inserts it when new).
  void Merge(std::uint64_t key, float lo, float hi);
  /// The key's range, or nullptr.
  const std::pair<float, float>* Find(std::uint64_t key) const;
  /// Keeps only the entries for which keep(key) is true.
  template <class Keep>
  void Retain(const Keep& keep);
  void Clear();
  std::size_t size() const { return size_; }

 private:
  struct Slot {
    std::uint64_t key{kEmpty};
    std::pair<float, float> range{0.0f, 0.0f};
  };
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};  // no packed voxel key is all ones
  std::size_t SlotOf(std::uint64_t key) const;
  void Grow();

  std::vector<Slot> slots_;
  std::size_t size_{0};
};

template <class Keep>
void VoxelHeightTable::Retain(const Keep& keep) {
  std::vector<Slot> old;
  old.swap(slots_);
  size_ = 0;
  slots_.assign(old.size(), Slot{});
  for (const Slot& s : old)
    if (s.key != kEmpty && keep(s.key)) Merge(s.key, s.range.first, s.range.second);
}

}  // namespace rover::perception
