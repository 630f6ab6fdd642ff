#pragma once
/// CropOctree: forget an OcTree's nodes outside a vertical cylinder, without OctoMap's
/// deleteNode().
///
/// Why not OcTree::deleteNode(key): it deletes a node's last child but leaves the node's
/// (now empty) child array allocated. The node itself is then deleted on the way up, and
/// ~OcTreeDataNode asserts `children == NULL`. Debian's liboctomap keeps its assertions, so
/// the rover aborted. And deleting the key of a pruned (merged) leaf only splits it into 8
/// children and deletes one of them: the tree grows instead of shrinking.
///
/// CropOctree walks the tree from the root instead. A subtree that lies wholly outside goes
/// at once. The walk recurses into nodes that cross the circle, and it keeps whole those
/// that lie inside. A node that loses all its children goes too, so no inner node is left
/// holding the stale value of children that are gone. Only OctoMap's public node API is used.
#include <Eigen/Core>
#include <cstddef>

namespace octomap {
class OcTree;
}

namespace rover::perception {

/// Removes every node of `tree` whose cube lies wholly outside the vertical cylinder of
/// radius `radius_m` around `center_W` (x, y), at any height. Leaves that cross the circle stay
/// whole. Inner nodes that lost children get their occupancy recomputed from the rest. Returns
/// the number of leaves removed.
std::size_t CropOctree(octomap::OcTree& tree, const Eigen::Vector2d& center_W, double radius_m);

}  // namespace rover::perception
