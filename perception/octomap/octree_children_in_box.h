#pragma once
/// ForChildrenInBox: the children of an OcTree node whose cube meets an inclusive key box, the
/// step both of ObstacleMapper's box walks take (the occupied leaves it extracts, the inner
/// nodes it recomputes), with the same overlap test OcTree::begin_leafs_bbx uses.
#include <octomap/OcTree.h>

namespace rover::perception {

/// Calls fn(child, child_key, depth + 1) for each existing child of `node` (at `depth`, centre
/// `key`) whose cube meets [lo, hi]; the children are as const as the tree and the node.
/// @pre node has children and depth < the tree depth.
template <class Tree, class Node, class Fn>
void ForChildrenInBox(Tree& tree, Node* node, const octomap::OcTreeKey& key, unsigned depth,
                      const octomap::OcTreeKey& lo, const octomap::OcTreeKey& hi, const Fn& fn) {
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
      fn(tree.getNodeChild(node, i), child, child_depth);
  }
}

}  // namespace rover::perception
