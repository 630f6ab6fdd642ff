#pragma once
/// TerrainModel: the immutable result of generating a scene (MuJoCo's model/state split: built
/// once, read by physics, sensors, camera and metrics; never changed while a run steps).
///
/// Raster geometry (same as nav::GridMap): cell (ix, iy) covers
/// [ix·res, (ix+1)·res) × [iy·res, (iy+1)·res) of the scene frame; a sample belongs to the cell
/// centre ((ix+0.5)·res, (iy+0.5)·res); ix grows east, iy north; index = iy·size_x + ix.
/// A terrain mesh uses the cell centres as its vertices.
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "sim/terrain/scene_spec.h"

namespace rover::sim {

struct RasterGeometry {
  double resolution_m{0.1};
  int size_x{0};
  int size_y{0};

  int num_cells() const { return size_x * size_y; }
  int Index(int ix, int iy) const { return iy * size_x + ix; }
  bool InBounds(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < size_x && iy < size_y; }
  Eigen::Vector2d CenterOf(int ix, int iy) const {
    return {(ix + 0.5) * resolution_m, (iy + 0.5) * resolution_m};
  }
  /// Cell holding p; std::nullopt outside the raster.
  std::optional<Eigen::Vector2i> CellOf(const Eigen::Vector2d& p) const;
};

/// A rock: a static convex hull. Rock frame R: origin at the ground point under the rock's
/// centre (center_W), z up, rotated by yaw_rad about z. The hull's ground ring (z = 0) is its
/// footprint; vertices below z = 0 are the buried part.
struct Rock {
  int id{0};
  Eigen::Vector3d center_W{0, 0, 0};  ///< ground point under the centre (z = terrain height)
  double diameter_m{0.0};             ///< footprint diameter at the ground (mean)
  double height_m{0.0};               ///< visible height above the ground at its centre
  double buried_m{0.0};               ///< depth of the hull below the ground
  double yaw_rad{0.0};
  double footprint_area_m2{0.0};      ///< area of the ground ring polygon
  int zone{-1};                       ///< index into SceneSpec::zones; −1 = scene background
  std::vector<Eigen::Vector3d> hull_R;  ///< hull vertices in the rock frame
  std::vector<Eigen::Vector2d> footprint_R;  ///< ground ring (convex polygon, CCW) in the rock frame
};

struct Crater {
  Eigen::Vector2d center_m{0, 0};
  double diameter_m{0.0};
  double depth_m{0.0};       ///< floor below the surrounding ground
  double rim_height_m{0.0};
  int zone{-1};
};

struct Pit {
  Eigen::Vector2d center_m{0, 0};
  double diameter_m{0.0};
  double depth_m{0.0};
  int zone{-1};
};

struct Crack {
  std::vector<Eigen::Vector2d> polyline_m;
  double width_m{0.0};
  double depth_m{0.0};
  int zone{-1};
};

struct TerrainModel {
  SceneSpec spec;             ///< the resolved specification it was generated from
  RasterGeometry grid;
  /// Ground surface (rocks excluded), quantised to the 16-bit heightmap encoding below, so a
  /// model loaded from heightmap.png equals the generated one exactly.
  std::vector<float> height_m;
  std::vector<std::uint8_t> ground_class;  ///< GroundClass value per cell
  std::vector<std::uint8_t> albedo_rgb;    ///< sRGB, 3 bytes per cell, rocks not painted in
  std::vector<Rock> rocks;
  std::vector<Crater> craters;
  std::vector<Pit> pits;
  std::vector<Crack> cracks;
  double height_offset_m{0.0};          ///< 16-bit encoding: height = offset + count × scale
  double height_scale_m_per_count{1.0};
  double elevation_offset_m{0.0};       ///< absolute elevation (DEM datum) = this + height

  /// Bilinear height between cell centres, clamped at the border.
  double HeightAt(const Eigen::Vector2d& p_m) const;
  /// Ground-truth class at p (nearest cell), std::nullopt outside.
  std::optional<GroundClass> ClassAt(const Eigen::Vector2d& p_m) const;
};

}  // namespace rover::sim
