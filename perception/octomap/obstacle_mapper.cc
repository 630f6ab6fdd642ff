#include "perception/octomap/obstacle_mapper.h"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <utility>
#include <vector>

#include "perception/octomap/octree_children_in_box.h"
#include "perception/octomap/octree_crop.h"
#include "perception/octomap/octree_inner_update.h"
#include "perception/octomap/voxel_height_table.h"

namespace rover::perception {
namespace {

// key (x, y, z) packed so that sorting groups columns and orders each column by height
std::uint64_t Pack(const octomap::OcTreeKey& k) {
  return (std::uint64_t(k[0]) << 32) | (std::uint64_t(k[1]) << 16) | std::uint64_t(k[2]);
}
octomap::OcTreeKey Unpack(std::uint64_t p) {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(p >> 32),
                            static_cast<octomap::key_type>((p >> 16) & 0xffff),
                            static_cast<octomap::key_type>(p & 0xffff));
}

// Calls fn(node, key, depth) for every occupied leaf below `node` (at `depth`, centre `key`)
// that overlaps the key box [lo, hi]: the leaves OcTree::begin_leafs_bbx(lo, hi) visits (the
// same overlap test on the same child keys), less the unoccupied ones. A subtree whose root is
// not occupied is skipped whole: an inner node holds the largest log-odds of its children
// (updateInnerOccupancy, and the crop keeps it), so none of its leaves is occupied either.
template <class Fn>
void ForOccupiedLeavesIn(const octomap::OcTree& tree, const octomap::OcTreeNode* node,
                         const octomap::OcTreeKey& key, unsigned depth,
                         const octomap::OcTreeKey& lo, const octomap::OcTreeKey& hi, const Fn& fn) {
  if (!tree.isNodeOccupied(node)) return;
  if (depth >= tree.getTreeDepth() || !tree.nodeHasChildren(node)) {
    fn(node, key, depth);
    return;
  }
  ForChildrenInBox(tree, node, key, depth, lo, hi,
                   [&](const octomap::OcTreeNode* child, const octomap::OcTreeKey& child_key,
                       unsigned child_depth) {
                     ForOccupiedLeavesIn(tree, child, child_key, child_depth, lo, hi, fn);
                   });
}

}  // namespace

struct ObstacleMapper::Tree {
  explicit Tree(double resolution) : octree(resolution) {}
  octomap::OcTree octree;
  std::vector<std::pair<std::uint64_t, float>> keyed;  // scratch: (voxel key, point z)
  std::vector<std::uint64_t> keys;                     // scratch: distinct voxel keys
  // the highest and lowest point height measured in each voxel ever hit (packed key): the
  // extraction compares true heights, not voxel centres (a 0.36 m rock is 3 or 4 voxels tall
  // depending on where the voxel grid cuts it, against a 0.33 m limit)
  VoxelHeightTable z_range;

  // bins points by voxel key: the distinct keys in `keys`, the heights merged into z_range
  void Bin() {
    std::sort(keyed.begin(), keyed.end());
    keys.clear();
    for (std::size_t i = 0; i < keyed.size();) {
      const std::uint64_t key = keyed[i].first;
      float lo = keyed[i].second, hi = lo;
      for (; i < keyed.size() && keyed[i].first == key; ++i) {
        lo = std::min(lo, keyed[i].second);
        hi = std::max(hi, keyed[i].second);
      }
      keys.push_back(key);
      z_range.Merge(key, lo, hi);
    }
  }
};

ObstacleMapper::ObstacleMapper(const ObstacleMapParams& params) : params_(params) {
  params_.Validate();
  tree_ = std::make_unique<Tree>(params_.octree_resolution_m);
}

ObstacleMapper::~ObstacleMapper() = default;

std::size_t ObstacleMapper::num_leaves() const { return tree_->octree.getNumLeafNodes(); }

void ObstacleMapper::Clear() {
  tree_->octree.clear();
  tree_->z_range.Clear();
}

ObstacleInsertStats ObstacleMapper::Insert(const std::vector<Eigen::Vector3f>& points_L,
                                           const Eigen::Isometry3d& X_WL) {
  ObstacleInsertStats stats;
  stats.points_in = static_cast<int>(points_L.size());
  if (!X_WL.matrix().allFinite()) {
    stats.points_invalid = stats.points_in;
    return stats;
  }
  auto& octree = tree_->octree;
  auto& keys = tree_->keys;
  auto& keyed = tree_->keyed;
  keyed.clear();
  keyed.reserve(points_L.size());

  // bin the valid, in-range points by voxel key
  const double min_r2 = params_.min_range_m * params_.min_range_m;
  const double max_r2 = params_.max_range_m * params_.max_range_m;
  const Eigen::Matrix3d R = X_WL.linear();
  const Eigen::Vector3d t = X_WL.translation();
  for (const auto& p_L : points_L) {
    if (!p_L.allFinite()) {
      ++stats.points_invalid;
      continue;
    }
    const Eigen::Vector3d p = p_L.cast<double>();
    const double r2 = p.squaredNorm();
    if (r2 < min_r2 || r2 > max_r2) {
      ++stats.points_out_of_range;
      continue;
    }
    const Eigen::Vector3d p_W = R * p + t;
    octomap::OcTreeKey key;
    if (!octree.coordToKeyChecked(p_W.x(), p_W.y(), p_W.z(), key)) {
      ++stats.points_out_of_range;
      continue;
    }
    keyed.emplace_back(Pack(key), static_cast<float>(p_W.z()));
    ++stats.points_used;
  }
  tree_->Bin();

  // one occupied update per distinct voxel; clear the band above each column's top hit
  const int band =
      static_cast<int>(std::lround(params_.clear_band_m / params_.octree_resolution_m));
  octomap::OcTreeKey touched_lo(0xffff, 0xffff, 0xffff), touched_hi(0, 0, 0);
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const octomap::OcTreeKey key = Unpack(keys[i]);
    for (int a = 0; a < 3; ++a) touched_lo[a] = std::min(touched_lo[a], key[a]);
    touched_hi[0] = std::max(touched_hi[0], key[0]);
    touched_hi[1] = std::max(touched_hi[1], key[1]);
    touched_hi[2] = std::max<octomap::key_type>(
        touched_hi[2], static_cast<octomap::key_type>(std::min(0xffff, key[2] + band)));
    octree.updateNode(key, true, /*lazy_eval=*/true);
    ++stats.voxels_hit;
    const bool column_top = i + 1 == keys.size() || (keys[i + 1] >> 16) != (keys[i] >> 16);
    if (!column_top) continue;
    for (int dz = 1; dz <= band && key[2] + dz <= 0xffff; ++dz) {
      octomap::OcTreeKey above = key;
      above[2] = static_cast<octomap::key_type>(key[2] + dz);
      const octomap::OcTreeNode* node = octree.search(above);
      if (node == nullptr || !octree.isNodeOccupied(node)) continue;
      octree.updateNode(above, false, /*lazy_eval=*/true);
      ++stats.voxels_cleared;
    }
  }
  if (!keys.empty() && octree.getRoot() != nullptr) {
    UpdateInnerOccupancyIn(octree, touched_lo, touched_hi);
  }
  return stats;
}

ObstacleInsertStats ObstacleMapper::InsertWithRayCasting(
    const std::vector<Eigen::Vector3f>& points_L, const Eigen::Isometry3d& X_WL) {
  ObstacleInsertStats stats;
  stats.points_in = static_cast<int>(points_L.size());
  if (!X_WL.matrix().allFinite()) {
    stats.points_invalid = stats.points_in;
    return stats;
  }
  octomap::Pointcloud cloud;
  cloud.reserve(points_L.size());
  tree_->keyed.clear();
  const double min_r2 = params_.min_range_m * params_.min_range_m;
  const double max_r2 = params_.max_range_m * params_.max_range_m;
  for (const auto& p_L : points_L) {
    if (!p_L.allFinite()) {
      ++stats.points_invalid;
      continue;
    }
    const double r2 = p_L.cast<double>().squaredNorm();
    if (r2 < min_r2 || r2 > max_r2) {
      ++stats.points_out_of_range;
      continue;
    }
    const Eigen::Vector3d p_W = X_WL * p_L.cast<double>();
    cloud.push_back(static_cast<float>(p_W.x()), static_cast<float>(p_W.y()),
                    static_cast<float>(p_W.z()));
    ++stats.points_used;
    octomap::OcTreeKey key;
    if (tree_->octree.coordToKeyChecked(p_W.x(), p_W.y(), p_W.z(), key))
      tree_->keyed.emplace_back(Pack(key), static_cast<float>(p_W.z()));
  }
  tree_->Bin();
  const Eigen::Vector3d o = X_WL.translation();
  tree_->octree.insertPointCloud(cloud, octomap::point3d(o.x(), o.y(), o.z()), params_.max_range_m);
  return stats;
}

nav::GridMap ObstacleMapper::Extract(const Eigen::Vector3d& p_WR) {
  const bool valid = p_WR.allFinite();
  nav::GridMap grid =
      MakeObstacleGrid(valid ? Eigen::Vector2d(p_WR.head<2>()) : Eigen::Vector2d::Zero(), params_);
  const int fine = params_.fine_per_cell();
  const int fx_size = grid.size_x() * fine, fy_size = grid.size_y() * fine;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> top(static_cast<std::size_t>(fx_size) * fy_size, nan);
  std::vector<float> bottom(top.size(), nan);
  if (!valid) {
    ExtractObstacles(top, bottom, fine, params_, &grid);
    return grid;
  }
  auto& octree = tree_->octree;

  // forget what is far behind: prune when the rover moved a quarter of the keep radius
  if ((p_WR.head<2>() - last_prune_W_).norm() > 0.25 * params_.keep_radius_m) {
    CropOctree(octree, p_WR.head<2>(), params_.keep_radius_m);
    tree_->z_range.Retain([&](std::uint64_t packed) {
      const octomap::point3d c = octree.keyToCoord(Unpack(packed));
      return Eigen::Vector2d(c.x() - p_WR.x(), c.y() - p_WR.y()).norm() <= params_.keep_radius_m;
    });
    last_prune_W_ = p_WR.head<2>();
  }

  // the top and bottom of the occupied voxels per fine column of the window
  const double res = params_.octree_resolution_m;
  const Eigen::Vector2d lo = grid.origin_W(), hi = grid.origin_W() + grid.length_m();
  const octomap::point3d bbx_min(lo.x() + 0.5 * res, lo.y() + 0.5 * res,
                                 p_WR.z() - params_.height_span_m);
  const octomap::point3d bbx_max(hi.x() - 0.5 * res, hi.y() - 0.5 * res,
                                 p_WR.z() + params_.height_span_m);
  octomap::OcTreeKey key_min, key_max;
  if (octree.getRoot() != nullptr && octree.coordToKeyChecked(bbx_min, key_min) &&
      octree.coordToKeyChecked(bbx_max, key_max)) {
    const auto leaf = [&](const octomap::OcTreeNode*, const octomap::OcTreeKey& key,
                          unsigned depth) {
      // a leaf may be a merged block of voxels: spread it over the columns it covers (voxel
      // edges lie on multiples of res, so rounding finds them exactly)
      const double size = octree.getNodeSize(depth);
      const double x = octree.keyToCoord(key[0], depth), y = octree.keyToCoord(key[1], depth);
      const double z = octree.keyToCoord(key[2], depth);
      const double half = 0.5 * size;
      float z_top = static_cast<float>(z + half - 0.5 * res);
      float z_bottom = static_cast<float>(z - half + 0.5 * res);
      // a single voxel with measured points: their true heights (merged blocks and voxels
      // without a record keep the voxel centres)
      if (size < 1.5 * res) {
        if (const auto* found = tree_->z_range.Find(Pack(key))) {
          z_bottom = found->first;
          z_top = found->second;
        }
      }
      const int fx0 = std::max(0, static_cast<int>(std::lround((x - half - lo.x()) / res)));
      const int fy0 = std::max(0, static_cast<int>(std::lround((y - half - lo.y()) / res)));
      const int fx1 = std::min(fx_size, static_cast<int>(std::lround((x + half - lo.x()) / res)));
      const int fy1 = std::min(fy_size, static_cast<int>(std::lround((y + half - lo.y()) / res)));
      for (int fy = fy0; fy < fy1; ++fy) {
        for (int fx = fx0; fx < fx1; ++fx) {
          const int index = fy * fx_size + fx;
          if (std::isnan(top[index]) || z_top > top[index]) top[index] = z_top;
          if (std::isnan(bottom[index]) || z_bottom < bottom[index]) bottom[index] = z_bottom;
        }
      }
    };
    const unsigned root_key = 1u << (octree.getTreeDepth() - 1);
    ForOccupiedLeavesIn(octree, octree.getRoot(), octomap::OcTreeKey(root_key, root_key, root_key),
                        0, key_min, key_max, leaf);
  }
  ExtractObstacles(top, bottom, fine, params_, &grid);
  return grid;
}

}  // namespace rover::perception
