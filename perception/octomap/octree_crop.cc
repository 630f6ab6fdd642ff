#include "perception/octomap/octree_crop.h"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>

namespace rover::perception {
namespace {

class Cropper {
 public:
  Cropper(octomap::OcTree& tree, const Eigen::Vector2d& center, double radius)
      : tree_(tree), c_(center), r2_(radius * radius) {}

  enum class Outcome { kUntouched, kChanged, kRemove };

  // Crops the subtree of `node` (at `depth`, addressed by `key`). kRemove: the node itself must
  // go (it lies wholly outside, or every child it had went); kChanged: nodes below it went.
  Outcome Crop(octomap::OcTreeNode* node, const octomap::OcTreeKey& key, unsigned depth) {
    const octomap::point3d p = tree_.keyToCoord(key, depth);
    const double half = 0.5 * tree_.getNodeSize(depth);
    const double dx = std::abs(p.x() - c_.x()), dy = std::abs(p.y() - c_.y());
    const double nx = std::max(0.0, dx - half), ny = std::max(0.0, dy - half);
    if (nx * nx + ny * ny > r2_) return Outcome::kRemove;  // wholly outside
    const double fx = dx + half, fy = dy + half;
    if (fx * fx + fy * fy <= r2_) return Outcome::kUntouched;  // wholly inside
    // a leaf across the circle stays whole
    if (!tree_.nodeHasChildren(node)) return Outcome::kUntouched;
    const octomap::key_type offset =
        static_cast<octomap::key_type>((1u << (tree_.getTreeDepth() - 1)) >> (depth + 1));
    bool changed = false;
    for (unsigned i = 0; i < 8; ++i) {
      if (!tree_.nodeChildExists(node, i)) continue;
      octomap::OcTreeKey child_key;
      octomap::computeChildKey(i, offset, key, child_key);
      const Outcome outcome = Crop(tree_.getNodeChild(node, i), child_key, depth + 1);
      if (outcome == Outcome::kRemove) Remove(node, i);
      changed = changed || outcome != Outcome::kUntouched;
    }
    if (!changed) return Outcome::kUntouched;
    if (!tree_.nodeHasChildren(node)) {
      FreeEmptyChildArray(node);
      return Outcome::kRemove;
    }
    node->updateOccupancyChildren();  // the max of the children left
    return Outcome::kChanged;
  }

  // Deletes child i of `parent` with its subtree.
  void Remove(octomap::OcTreeNode* parent, unsigned i) {
    MakeLeaf(tree_.getNodeChild(parent, i));
    tree_.deleteNodeChild(parent, i);
  }

  // Turns an inner node into a leaf that deleteNodeChild can free. The public API frees a child
  // array only through pruneNode, and that needs 8 equal leaf children: make each child a leaf
  // first, add the missing ones, give them one value and prune.
  void MakeLeaf(octomap::OcTreeNode* node) {
    if (!tree_.nodeHasChildren(node)) return;
    for (unsigned i = 0; i < 8; ++i)
      if (tree_.nodeChildExists(node, i)) MakeLeaf(tree_.getNodeChild(node, i));
    FreeEmptyChildArray(node);
  }

  // `node`'s children are all leaves or gone (its array may be allocated yet empty, which
  // nodeHasChildren cannot tell): fill it with 8 equal leaves and prune them, array and all.
  void FreeEmptyChildArray(octomap::OcTreeNode* node) {
    for (unsigned i = 0; i < 8; ++i) {
      octomap::OcTreeNode* child = tree_.nodeChildExists(node, i) ? tree_.getNodeChild(node, i)
                                                                  : tree_.createNodeChild(node, i);
      child->setLogOdds(0.0f);
    }
    tree_.pruneNode(node);
  }

 private:
  octomap::OcTree& tree_;
  Eigen::Vector2d c_;
  double r2_;
};

}  // namespace

std::size_t CropOctree(octomap::OcTree& tree, const Eigen::Vector2d& center_W, double radius_m) {
  octomap::OcTreeNode* root = tree.getRoot();
  if (root == nullptr) return 0;
  const std::size_t before = tree.getNumLeafNodes();
  const octomap::key_type mid = static_cast<octomap::key_type>(1u << (tree.getTreeDepth() - 1));
  Cropper cropper(tree, center_W, radius_m);
  if (cropper.Crop(root, octomap::OcTreeKey(mid, mid, mid), 0) == Cropper::Outcome::kRemove) {
    tree.clear();
    return before;
  }
  const std::size_t after = tree.getNumLeafNodes();
  return before > after ? before - after : 0;
}

}  // namespace rover::perception
