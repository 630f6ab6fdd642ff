#pragma once
/// UpdateInnerOccupancyIn: OcTree::updateInnerOccupancy() limited to the nodes whose cube meets a
/// key box.
///
/// After lazy leaf updates (updateNode(..., lazy_eval = true)) inside the box only the inner
/// nodes above them can be stale; each inner node holds the largest log-odds of its children.
/// OctoMap's own call walks the whole tree, which grows with the map (ObstacleMapper keeps a
/// 40 m radius of ground voxels); this walk grows with the region a scan touched.
namespace octomap {
class OcTree;
class OcTreeKey;
}  // namespace octomap

namespace rover::perception {

/// Recomputes, bottom-up, every inner node of `tree` whose cube meets the inclusive key box
/// [lo, hi]. The others are left as they are.
void UpdateInnerOccupancyIn(octomap::OcTree& tree, const octomap::OcTreeKey& lo,
                            const octomap::OcTreeKey& hi);

}  // namespace rover::perception
