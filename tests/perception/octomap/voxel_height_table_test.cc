#include "perception/octomap/voxel_height_table.h"

#include <doctest/doctest.h>

#include <map>
#include <random>

namespace rover::perception {
namespace {

TEST_CASE("The voxel height table keeps each key's lowest and highest height, as a map does") {
  VoxelHeightTable table;
  std::map<std::uint64_t, std::pair<float, float>> ref;
  std::mt19937_64 gen(1);
  std::uniform_int_distribution<std::uint64_t> key(0, 40000);  // many repeats
  std::uniform_real_distribution<float> z(-2.0f, 2.0f);
  for (int i = 0; i < 200000; ++i) {
    const std::uint64_t k = key(gen) * 65537;
    const float a = z(gen), b = a + 0.1f * z(gen) * z(gen);
    table.Merge(k, std::min(a, b), std::max(a, b));
    auto [it, fresh] = ref.try_emplace(k, std::min(a, b), std::max(a, b));
    if (!fresh) {
      it->second.first = std::min(it->second.first, std::min(a, b));
      it->second.second = std::max(it->second.second, std::max(a, b));
    }
  }
  CHECK(table.size() == ref.size());
  int wrong = 0;
  for (const auto& [k, r] : ref) {
    const auto* got = table.Find(k);
    wrong += got == nullptr || *got != r;
  }
  CHECK(wrong == 0);
  CHECK(table.Find(7) == nullptr);  // 7 is no multiple of 65537

  // retaining the even keys drops exactly the odd ones
  table.Retain([](std::uint64_t k) { return k % 2 == 0; });
  std::size_t even = 0;
  for (const auto& [k, r] : ref) {
    if (k % 2 == 0) {
      ++even;
      REQUIRE(table.Find(k) != nullptr);
      CHECK(*table.Find(k) == r);
    } else {
      CHECK(table.Find(k) == nullptr);
    }
  }
  CHECK(table.size() == even);
  table.Clear();
  CHECK(table.size() == 0);
  CHECK(table.Find(ref.begin()->first) == nullptr);
}

}  // namespace
}  // namespace rover::perception
