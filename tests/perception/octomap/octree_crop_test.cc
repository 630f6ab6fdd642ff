#include "perception/octomap/octree_crop.h"

#include <doctest/doctest.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <tuple>
#include <vector>

namespace rover::perception {
namespace {

using Leaf = std::tuple<double, double, double, double, float>;  // x, y, z, size, log-odds

std::vector<Leaf> Leaves(const octomap::OcTree& tree) {
  std::vector<Leaf> leaves;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it)
    leaves.emplace_back(it.getX(), it.getY(), it.getZ(), it.getSize(), it->getLogOdds());
  std::sort(leaves.begin(), leaves.end());
  return leaves;
}

// distance in x, y from c to the nearest point of the leaf's square
double NearestDistance(const Leaf& leaf, const Eigen::Vector2d& c) {
  const double half = 0.5 * std::get<3>(leaf);
  const double nx = std::max(0.0, std::abs(std::get<0>(leaf) - c.x()) - half);
  const double ny = std::max(0.0, std::abs(std::get<1>(leaf) - c.y()) - half);
  return std::hypot(nx, ny);
}

// scattered single voxels plus merged free blocks (pruned leaves of several sizes)
octomap::OcTree ScatteredTree() {
  octomap::OcTree tree(0.1);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> xy(-30.0, 30.0), z(-1.0, 1.0);
  for (int i = 0; i < 3000; ++i) tree.updateNode(xy(rng), xy(rng), z(rng), true);
  for (int b = 0; b < 12; ++b) {
    const double x0 = std::floor(xy(rng)) + 0.05, y0 = std::floor(xy(rng)) + 0.05;
    for (int i = 0; i < 16; ++i)
      for (int j = 0; j < 16; ++j)
        for (int k = 0; k < 8; ++k)
          tree.updateNode(x0 + 0.1 * i, y0 + 0.1 * j, 0.05 + 0.1 * k, false);
  }
  tree.updateInnerOccupancy();
  tree.prune();
  return tree;
}

TEST_CASE("Cropping removes exactly the leaves wholly outside the cylinder and keeps the rest") {
  octomap::OcTree tree = ScatteredTree();
  const std::vector<Leaf> before = Leaves(tree);
  const double max_size =
      std::get<3>(*std::max_element(before.begin(), before.end(), [](const Leaf& a, const Leaf& b) {
        return std::get<3>(a) < std::get<3>(b);
      }));
  REQUIRE(max_size >= 0.8);  // the free blocks were merged into coarse leaves
  const Eigen::Vector2d c(3.0, -2.0);
  const double r = 12.0;
  std::vector<Leaf> expected;
  for (const Leaf& leaf : before)
    if (NearestDistance(leaf, c) <= r) expected.push_back(leaf);
  REQUIRE(expected.size() > 100);
  REQUIRE(expected.size() < before.size() / 2);

  const std::size_t removed = CropOctree(tree, c, r);
  CHECK(removed == before.size() - expected.size());
  CHECK(Leaves(tree) == expected);
  CHECK(tree.size() == tree.calcNumNodes());  // OctoMap's node count kept in step
}

TEST_CASE(
    "A lone voxel whose parents have no other child is removed (OctoMap's deleteNode asserts)") {
  octomap::OcTree tree(0.1);
  tree.updateNode(0.05, 0.05, 0.05, true);
  tree.updateNode(25.05, 0.05, 0.05, true);  // alone under its parents up to depth 7
  CHECK(tree.getNumLeafNodes() == 2);
  CHECK(CropOctree(tree, {0.0, 0.0}, 5.0) == 1);
  const std::vector<Leaf> leaves = Leaves(tree);
  REQUIRE(leaves.size() == 1);
  CHECK(std::get<0>(leaves[0]) == doctest::Approx(0.05).epsilon(1e-6));
  // the tree keeps working: the removed place can be mapped again
  tree.updateNode(25.05, 0.05, 0.05, true);
  CHECK(tree.getNumLeafNodes() == 2);
}

TEST_CASE("Inner nodes that lost children take their occupancy from the children left") {
  octomap::OcTree tree(0.1);
  // both voxels under one 6.4 m node (depth 10): the near one free, the far one occupied
  tree.updateNode(9.85, 0.05, 0.05, false);
  tree.updateNode(12.05, 0.05, 0.05, true);
  tree.updateInnerOccupancy();
  const octomap::OcTreeNode* coarse = tree.search(9.85, 0.05, 0.05, 10);
  REQUIRE(coarse != nullptr);
  REQUIRE(tree.search(12.05, 0.05, 0.05, 10) == coarse);
  CHECK(tree.isNodeOccupied(coarse));  // max of the children
  CropOctree(tree, {0.0, 0.0}, 10.0);
  CHECK(tree.getNumLeafNodes() == 1);
  coarse = tree.search(9.85, 0.05, 0.05, 10);
  REQUIRE(coarse != nullptr);
  CHECK_FALSE(tree.isNodeOccupied(coarse));
  CHECK(tree.search(12.05, 0.05, 0.05) == nullptr);
}

TEST_CASE("Cropping an empty tree or all of a tree leaves an empty, usable tree") {
  octomap::OcTree tree(0.1);
  CHECK(CropOctree(tree, {0.0, 0.0}, 5.0) == 0);
  tree.updateNode(20.05, 20.05, 0.05, true);
  tree.updateNode(-20.05, 20.05, 0.05, true);
  CHECK(CropOctree(tree, {0.0, 0.0}, 5.0) == 2);
  CHECK(tree.getNumLeafNodes() == 0);
  CHECK(tree.size() == 0);
  tree.updateNode(0.05, 0.05, 0.05, true);
  CHECK(tree.getNumLeafNodes() == 1);
}

}  // namespace
}  // namespace rover::perception
