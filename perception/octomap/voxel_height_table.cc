#include "perception/octomap/voxel_height_table.h"

#include <algorithm>

namespace rover::perception {

std::size_t VoxelHeightTable::SlotOf(std::uint64_t key) const {
  // the key is x << 32 | y << 16 | z (16 bits each). A block of 16³ voxels gets a random base
  // (splitmix64's finaliser of its key) and its voxels consecutive slots from there in Morton
  // order: an octree walk visits voxels in Morton order, so its lookups stay in a few
  // kilobytes of the table instead of one cache miss each
  constexpr std::uint64_t kLow = (0xfull << 32) | (0xfull << 16) | 0xfull;
  std::uint64_t h = (key & ~kLow) + 0x9e3779b97f4a7c15ull;
  h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ull;
  h = (h ^ (h >> 27)) * 0x94d049bb133111ebull;
  h ^= h >> 31;
  const std::uint64_t x = (key >> 32) & 0xf, y = (key >> 16) & 0xf, z = key & 0xf;
  std::uint64_t morton = 0;
  for (int b = 0; b < 4; ++b)
    morton |= (((x >> b) & 1) << (3 * b + 2)) | (((y >> b) & 1) << (3 * b + 1)) |
              (((z >> b) & 1) << (3 * b));
  return static_cast<std::size_t>(h + morton) & (slots_.size() - 1);
}

void VoxelHeightTable::Grow() {
  std::vector<Slot> old;
  old.swap(slots_);
  slots_.assign(std::max<std::size_t>(1024, 2 * old.size()), Slot{});
  size_ = 0;
  for (const Slot& s : old)
    if (s.key != kEmpty) Merge(s.key, s.range.first, s.range.second);
}

void VoxelHeightTable::Merge(std::uint64_t key, float lo, float hi) {
  if (2 * (size_ + 1) > slots_.size()) Grow();
  const std::size_t mask = slots_.size() - 1;
  for (std::size_t i = SlotOf(key);; i = (i + 1) & mask) {
    Slot& s = slots_[i];
    if (s.key == key) {
      s.range.first = std::min(s.range.first, lo);
      s.range.second = std::max(s.range.second, hi);
      return;
    }
    if (s.key == kEmpty) {
      s.key = key;
      s.range = {lo, hi};
      ++size_;
      return;
    }
  }
}

const std::pair<float, float>* VoxelHeightTable::Find(std::uint64_t key) const {
  if (slots_.empty()) return nullptr;
  const std::size_t mask = slots_.size() - 1;
  for (std::size_t i = SlotOf(key);; i = (i + 1) & mask) {
    const Slot& s = slots_[i];
    if (s.key == key) return &s.range;
    if (s.key == kEmpty) return nullptr;
  }
}

void VoxelHeightTable::Clear() {
  slots_.clear();
  size_ = 0;
}

}  // namespace rover::perception
