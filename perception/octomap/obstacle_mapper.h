#pragma once
/// ObstacleMapper: the safe mode's obstacle map (the paper's §III-D) on an OctoMap OcTree
/// (Hornung et al. 2013). This header has no OctoMap types; the tree lives behind a pimpl.
///
/// Why not OcTree::insertPointCloud: its free-space ray casting updates every voxel along
/// every ray (~680 k voxels for a 23 k-point scan at 0.1 m, 0.3–0.8 s here), and the
/// obstacle map needs none of them but those just above the ground. Insert() instead
///  - drops invalid and out-of-range points, bins the rest by integer octree key and sorts the
///    keys (deterministic, one updateNode per distinct voxel, lazy inner updates);
///  - clears only the output's band: in each hit column, the voxels already in the tree within
///    clear_band_m above the highest hit lose occupancy (they were seen through);
///  - keeps, per voxel hit, the highest and lowest point height measured in it, so that the
///    extraction compares true heights rather than voxel centres (0.1 m voxels quantise a rock
///    of 0.36 m to 0.3 m, under a 0.33 m limit);
///  - prunes voxels farther than keep_radius_m from the rover, so memory stays bounded.
/// InsertWithRayCasting() is the naive insertPointCloud on the same tree (for the benchmark
/// and for cross-checks; it records the point heights too). Extract() reads the occupied voxels
/// around the rover into a surface raster (per column the highest point of its highest
/// occupied voxel, the lowest of its lowest) and applies ExtractObstacles()
/// (perception/obstacle_grid.h).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "nav/grid_map.h"
#include "perception/obstacle_grid.h"

namespace rover::perception {

struct ObstacleInsertStats {
  int points_in{0};
  int points_used{0};
  int points_invalid{0};       ///< NaN / infinite coordinates or sensor pose
  int points_out_of_range{0};  ///< outside [min_range_m, max_range_m] or the octree's extent
  int voxels_hit{0};           ///< distinct voxels updated as occupied
  int voxels_cleared{0};       ///< existing voxels in the clear band updated as free
};

class ObstacleMapper {
 public:
  /// @throws std::invalid_argument from params.Validate().
  explicit ObstacleMapper(const ObstacleMapParams& params);
  ~ObstacleMapper();
  ObstacleMapper(const ObstacleMapper&) = delete;
  ObstacleMapper& operator=(const ObstacleMapper&) = delete;

  const ObstacleMapParams& params() const { return params_; }

  /// Fuses one cloud of sensor-frame points taken from the sensor pose X_WL (fast path).
  ObstacleInsertStats Insert(const std::vector<Eigen::Vector3f>& points_L,
                             const Eigen::Isometry3d& X_WL);
  /// The same points as Insert() keeps (valid, in range) through OcTree::insertPointCloud with
  /// free-space ray casting and no lazy evaluation: OctoMap's standard path.
  ObstacleInsertStats InsertWithRayCasting(const std::vector<Eigen::Vector3f>& points_L,
                                           const Eigen::Isometry3d& X_WL);

  /// The rover-centred obstacle grid around p_WR (MakeObstacleGrid geometry) with the layers of
  /// ExtractObstacles(). Prunes the tree first when the rover moved far since the last prune.
  /// A non-finite p_WR gives an all-unknown grid centred on the origin.
  nav::GridMap Extract(const Eigen::Vector3d& p_WR);

  /// Voxels (leaves) in the tree.
  std::size_t num_leaves() const;
  void Clear();

 private:
  struct Tree;
  ObstacleMapParams params_;
  std::unique_ptr<Tree> tree_;
  Eigen::Vector2d last_prune_W_{0.0, 0.0};
};

}  // namespace rover::perception
