#pragma once
/// Level of detail for the camera (GL-free, so it is tested without a context).
///
/// The height raster is cut into square tiles of T cells (RenderSettings::tile_cells). A tile is
/// drawn from one of the nested grids of level l = 0..L−1 (vertex spacing 2^l cells, so the
/// coarsest level is one quad per tile), chosen per frame as the coarsest level whose height
/// error, projected at the tile's distance, stays below a pixel budget (a screen-space-error LOD
/// in the spirit of Ulrich's chunked LOD). Tiles at different levels meet with cracks; each tile
/// hangs a skirt down to below its lowest height, which hides them. Beyond the raster an apron of
/// coarse tiles (border heights, `scale` cells per vertex step) continues the ground to the
/// horizon. Rocks are binned the same way and drawn largest first, down to a size on screen.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

#include "sim/terrain/terrain_model.h"

namespace rover::sim {

/// A tile: vertices at cells origin + k·scale·2^l, k = 0..T/2^l, clamped into the raster.
struct TerrainTile {
  Eigen::Vector2i origin_cell{0, 0};  ///< may be negative (apron)
  int scale{1};                       ///< cells per level-0 step: 1 in the raster, >1 in the apron
  bool apron{false};
  Eigen::AlignedBox3d box_W;   ///< bounds of its surface
  std::vector<float> error_m;  ///< height error of each level vs the raster, m
};

struct TerrainTiling {
  int tile_cells{32};
  int levels{6};  ///< log2(tile_cells) + 1
  std::vector<TerrainTile> tiles;
  Eigen::AlignedBox3d bounds_W;  ///< of the raster (not the apron) and the rocks
};

/// Cuts the terrain into tiles and measures each level's error.
/// @pre tile_cells is a power of two >= 2 and the raster is not empty (demanded).
TerrainTiling BuildTerrainTiling(const TerrainModel& terrain, int tile_cells, double apron_m);

/// A convex volume as inward-facing planes n·p + d >= 0.
struct ConvexVolume {
  std::vector<Eigen::Vector4d> planes;
  /// False only when the box is certainly outside (conservative test).
  bool MayIntersect(const Eigen::AlignedBox3d& box) const;
};

/// The view frustum of a pinhole camera (side planes through the image borders, near, far).
ConvexVolume ViewFrustum(const Eigen::Isometry3d& X_WC, double fx, double fy, double cx, double cy,
                         int width_px, int height_px, double near_m, double far_m);

/// One tile to draw at one level.
struct TileDraw {
  int tile{0};
  int level{0};
};

/// Visible tiles and their levels: culled by `volume`; level = coarsest with
/// error · pixels_per_m_at_1m / distance <= max_error_px, where distance is from `eye_W` to the
/// tile box (>= min_distance_m). With an orthographic view pass eye_W = NaN and the level is
/// the coarsest with error <= max_error_px / pixels_per_m_at_1m.
std::vector<TileDraw> SelectTiles(const TerrainTiling& tiling, const ConvexVolume& volume,
                                  const Eigen::Vector3d& eye_W, double pixels_per_m_at_1m,
                                  double max_error_px, double min_distance_m = 1e-3);

/// Rocks grouped into square bins, each bin's rocks sorted by decreasing diameter.
struct RockBin {
  Eigen::AlignedBox3d box_W;
  std::vector<int> rocks;          ///< indices into TerrainModel::rocks, largest first
  std::vector<double> diameter_m;  ///< bounding diameter of each, same order
};

/// Bins of `bin_m` metres; rocks without volume are left out.
std::vector<RockBin> BinRocks(const TerrainModel& terrain, double bin_m);

/// Bounding box of a rock in the world.
Eigen::AlignedBox3d RockBox(const Rock& rock);
/// The rock-to-world transform (yaw about z, then translate to center_W).
Eigen::Isometry3d RockPose(const Rock& rock);

}  // namespace rover::sim
