#include "perception/octomap/octree_inner_update.h"

#include <doctest/doctest.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <random>
#include <tuple>
#include <vector>

namespace rover::perception {
namespace {

using Node = std::tuple<unsigned, double, double, double, float>;  // depth, x, y, z, log-odds

// every node, inner ones included
std::vector<Node> Nodes(const octomap::OcTree& tree) {
  std::vector<Node> out;
  for (auto it = tree.begin_tree(), end = tree.end_tree(); it != end; ++it)
    out.emplace_back(it.getDepth(), it.getX(), it.getY(), it.getZ(), it->getLogOdds());
  std::sort(out.begin(), out.end());
  return out;
}

// an old map (consistent), then lazy hits and misses in the box [-3, 3]² × [0, 1] m
void Fill(octomap::OcTree& tree, bool lazy_box_updates) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> far(-30.0, 30.0), z(-1.0, 1.0), near(-3.0, 3.0),
      up(0.0, 1.0);
  for (int i = 0; i < 4000; ++i) tree.updateNode(far(rng), far(rng), z(rng), true);
  for (int i = 0; i < 600; ++i) tree.updateNode(far(rng), far(rng), z(rng), false);
  tree.updateInnerOccupancy();
  for (int i = 0; i < 2000; ++i)
    tree.updateNode(near(rng), near(rng), up(rng), i % 3 != 0, lazy_box_updates);
}

TEST_CASE("Updating the inner nodes over the touched box equals OctoMap's whole-tree update") {
  octomap::OcTree full(0.1), boxed(0.1);
  Fill(full, true);
  Fill(boxed, true);
  full.updateInnerOccupancy();
  octomap::OcTreeKey lo, hi;
  REQUIRE(boxed.coordToKeyChecked(-3.0, -3.0, 0.0, lo));
  REQUIRE(boxed.coordToKeyChecked(3.0, 3.0, 1.0, hi));
  UpdateInnerOccupancyIn(boxed, lo, hi);
  const auto a = Nodes(full), b = Nodes(boxed);
  REQUIRE(a.size() == b.size());
  CHECK(a == b);
}

TEST_CASE("Inner nodes above lazy updates outside the box stay stale") {
  // the test above can fail: a box that misses the updates leaves their parents as they were
  octomap::OcTree full(0.1), boxed(0.1);
  Fill(full, true);
  Fill(boxed, true);
  full.updateInnerOccupancy();
  octomap::OcTreeKey lo, hi;
  REQUIRE(boxed.coordToKeyChecked(20.0, 20.0, 0.0, lo));
  REQUIRE(boxed.coordToKeyChecked(25.0, 25.0, 1.0, hi));
  UpdateInnerOccupancyIn(boxed, lo, hi);
  CHECK(Nodes(full) != Nodes(boxed));
}

}  // namespace
}  // namespace rover::perception
