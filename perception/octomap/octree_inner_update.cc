#include "perception/octomap/octree_inner_update.h"

#include <octomap/OcTree.h>

namespace rover::perception {
namespace {

void Recurse(octomap::OcTree& tree, octomap::OcTreeNode* node, const octomap::OcTreeKey& key,
             unsigned depth, const octomap::OcTreeKey& lo, const octomap::OcTreeKey& hi) {
  if (depth >= tree.getTreeDepth() || !tree.nodeHasChildren(node)) return;
  const unsigned child_depth = depth + 1;
  // half the child's cube side in keys (0 at the leaves: their cube is the key itself)
  const auto offset =
      static_cast<octomap::key_type>((1u << (tree.getTreeDepth() - 1)) >> child_depth);
  for (unsigned i = 0; i < 8; ++i) {
    if (!tree.nodeChildExists(node, i)) continue;
    octomap::OcTreeKey child;
    octomap::computeChildKey(i, offset, key, child);
    if (lo[0] <= child[0] + offset && hi[0] >= child[0] - offset && lo[1] <= child[1] + offset &&
        hi[1] >= child[1] - offset && lo[2] <= child[2] + offset && hi[2] >= child[2] - offset)
      Recurse(tree, tree.getNodeChild(node, i), child, child_depth, lo, hi);
  }
  node->updateOccupancyChildren();
}

}  // namespace

void UpdateInnerOccupancyIn(octomap::OcTree& tree, const octomap::OcTreeKey& lo,
                            const octomap::OcTreeKey& hi) {
  if (tree.getRoot() == nullptr) return;
  const auto root = static_cast<octomap::key_type>(1u << (tree.getTreeDepth() - 1));
  Recurse(tree, tree.getRoot(), octomap::OcTreeKey(root, root, root), 0, lo, hi);
}

}  // namespace rover::perception
