#pragma once
/// The safe mode's obstacle grid (the paper's §III-D) from a surface raster: rocks and pits
/// are found from height differences against the LOCAL ground, not against one global plane,
/// so that a slope is not an obstacle.
///
/// Input: per fine column (one voxel column) of the output window, the top and the bottom of
/// its occupied voxels (NaN = never observed), `fine_per_cell`² fine columns per output cell.
/// The bottom matters for pits: a pit's floor is rarely seen, but the rays that enter it hit its
/// far wall below the rim, in the same column as the rim's top. For each output cell
///  1. its representative ground height is the median of its fine columns;
///  2. the local ground is a plane fitted to those medians over a ground_window_m square
///     around the cell, robustly: least squares, then refitted (3 times) on the medians within
///     max(2.5·1.4826·MAD, ground_inlier_min_m) of the plane, so rocks and pits covering less
///     than half of the window do not bend it;
///  3. two levels of occupancy, because the rover can straddle between its wheels a rock lower
///     than its belly:
///      - 100 ("nothing of the rover may pass over this"): at least min_hazard_columns of its
///        fine columns rise (top) more than body_clearance_m above that plane, or sink
///        (bottom) more than hazard_depth_m below it (pits are always 100);
///      - step_occupancy (default 90, "a wheel must not touch this"): otherwise, at least
///        min_hazard_columns of its fine columns rise more than hazard_height_m (the wheels'
///        climbable step) above the plane;
///     free (0) when observed otherwise; unknown (−1) when none of its columns was observed or
///     the window holds fewer than 3 observed cells.
///     A planner that only knows "occupied" treats both levels as obstacles (≥ step_occupancy);
///     one that knows the wheel tracks may let the body pass over step cells.
/// The OctoMap adapter (perception/octomap/obstacle_mapper.h) builds the surface raster.
#include <Eigen/Core>
#include <vector>

#include "nav/grid_map.h"

namespace rover::perception {

struct ObstacleMapParams {
  double resolution_m{0.5};          ///< output cell size, [0.05, 5] m
  double size_m{20.0};               ///< side of the rover-centred output square, [1, 200] m
  double octree_resolution_m{0.1};   ///< voxel size; resolution_m must be a multiple of it
  double min_range_m{0.3};           ///< points closer to the sensor are dropped, m
  double max_range_m{12.0};          ///< points farther from the sensor are dropped, m
  double hazard_height_m{0.25};      ///< rock: rises more than this above the local ground, m
  double hazard_depth_m{0.25};       ///< pit: sinks more than this below the local ground, m
  double body_clearance_m{0.6};      ///< rises more than this → 100 (the belly would touch);
                                     ///< between hazard_height_m and this → step_occupancy;
                                     ///< must be > hazard_height_m, ≤ 10 m
  int step_occupancy{90};            ///< occupancy of a cell a wheel must not touch but the
                                     ///< body may pass over, [1, 99]
  double ground_window_m{4.5};       ///< side of the window of the local ground plane, m
  double ground_inlier_min_m{0.05};  ///< smallest inlier band of the robust plane fit, m
  int min_hazard_columns{1};         ///< fine columns beyond a limit that make a cell occupied
  double clear_band_m{0.5};          ///< free space asserted above each hit column, [0, 5] m
  double height_span_m{15.0};        ///< voxels farther than this above/below the rover are
                                     ///< ignored by the extraction, m
  double keep_radius_m{40.0};        ///< voxels farther than this from the rover are pruned, m
  /// A free cell that rises more than this and touches an occupied one is the same rock's flank:
  /// it is marked step_occupancy (a wheel rolling onto any part of a rock it cannot climb is a
  /// hazard), [0, hazard_height_m] m; 0 = off. 0.15 m, half the rover's 0.33 m step: lower, a
  /// low rock beside a tall one would be taken for its flank.
  double flank_height_m{0.15};
  /// Threads sharing the ground fits' rows, 1..16 (the result does not depend on it).
  int threads{2};

  template <class A>
  void Serialize(A* a) {
    a->Visit("resolution_m", &resolution_m);
    a->Visit("size_m", &size_m);
    a->Visit("octree_resolution_m", &octree_resolution_m);
    a->Visit("min_range_m", &min_range_m);
    a->Visit("max_range_m", &max_range_m);
    a->Visit("hazard_height_m", &hazard_height_m);
    a->Visit("hazard_depth_m", &hazard_depth_m);
    a->Visit("body_clearance_m", &body_clearance_m);
    a->Visit("step_occupancy", &step_occupancy);
    a->Visit("ground_window_m", &ground_window_m);
    a->Visit("ground_inlier_min_m", &ground_inlier_min_m);
    a->Visit("min_hazard_columns", &min_hazard_columns);
    a->Visit("clear_band_m", &clear_band_m);
    a->Visit("height_span_m", &height_span_m);
    a->Visit("keep_radius_m", &keep_radius_m);
    a->Visit("flank_height_m", &flank_height_m);
    a->Visit("threads", &threads);
  }
  void Validate() const;      ///< throws std::invalid_argument naming the field
  int cells() const;          ///< output cells per side
  int fine_per_cell() const;  ///< voxel columns per output cell side
};

/// The output grid geometry for a rover at p_WR: size_m square, origin on a multiple of
/// resolution_m, the rover in the central cell.
nav::GridMap MakeObstacleGrid(const Eigen::Vector2d& p_WR, const ObstacleMapParams& params);

/// Fills the layers "occupancy" (0 / step_occupancy / 100 / −1), "ground_m" (local ground plane
/// height at the cell centre, NaN unknown), "rise_m" and "sink_m" (largest height above / depth
/// below the ground plane of the cell's columns, NaN unknown) of `grid` from the column rasters.
/// @pre top_m and bottom_m have (grid.size_x()·fine)·(grid.size_y()·fine) values, row-major,
/// fine column (fx, fy) inside output cell (fx / fine, fy / fine) (demanded).
void ExtractObstacles(const std::vector<float>& top_m, const std::vector<float>& bottom_m, int fine,
                      const ObstacleMapParams& params, nav::GridMap* grid);

}  // namespace rover::perception
