#include "perception/octomap/octree_inner_update.h"

#include <octomap/OcTree.h>

#include "perception/octomap/octree_children_in_box.h"

namespace rover::perception {
namespace {

void Recurse(octomap::OcTree& tree, octomap::OcTreeNode* node, const octomap::OcTreeKey& key,
             unsigned depth, const octomap::OcTreeKey& lo, const octomap::OcTreeKey& hi) {
  if (depth >= tree.getTreeDepth() || !tree.nodeHasChildren(node)) return;
  ForChildrenInBox(
      tree, node, key, depth, lo, hi,
      [&](octomap::OcTreeNode* child, const octomap::OcTreeKey& child_key, unsigned child_depth) {
        Recurse(tree, child, child_key, child_depth, lo, hi);
      });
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
