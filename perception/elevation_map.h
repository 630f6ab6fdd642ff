#pragma once
/// ElevationMap: a rover-centred 2.5D height map fused from point clouds, a deterministic CPU
/// counterpart of elevation_mapping_cupy (Miki et al. 2022, after Fankhauser et al. 2014).
///
/// Each cell holds a height estimate and its variance. A measurement z with range r from the
/// sensor carries the variance σ(r)² with σ(r) = noise_base_m + noise_per_m·r and is fused into
/// its cell as a 1-D Kalman update. A measurement far above the estimate (Mahalanobis distance
/// > mahalanobis_threshold) resets the cell to the new, higher surface (the top of a rock seen
/// after its side); one far below is not fused and only inflates the cell's variance by
/// outlier_variance_m2 (the side of an obstacle seen through the top's footprint).
///
/// The map moves with the rover as a circular buffer: world cell (gx, gy) (integer, global)
/// lives in storage slot (gx mod N, gy mod N), so MoveTo() clears only the strips of cells that
/// leave the window and never copies the grid. ToGridMap() copies the current window out as a
/// nav::GridMap and fills small holes there (inpainting never feeds back into the fusion).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "nav/grid_map.h"

namespace rover::perception {

struct ElevationMapParams {
  double resolution_m{0.1};           ///< cell size, [0.01, 2] m
  double size_m{20.0};                ///< side of the square window, [1, 500] m (rounded to cells)
  double min_range_m{0.3};            ///< points closer to the sensor are dropped (rover body), m
  double max_range_m{15.0};           ///< points farther from the sensor are dropped, m
  double noise_base_m{0.01};          ///< σ of a height measurement at zero range, m
  double noise_per_m{0.002};          ///< growth of σ with range, m per m
  double mahalanobis_threshold{3.0};  ///< beyond this, a higher point resets its cell, (0, 100]
  double outlier_variance_m2{1e-4};   ///< variance added to a cell by a much lower point, m²
  double min_variance_m2{1e-6};       ///< floor of the fused variance, m²
  int inpaint_passes{2};              ///< hole-filling passes in ToGridMap(), 0..10
  int inpaint_min_neighbors{5};  ///< a hole cell is filled when ≥ this many of its 8 neighbours
                                 ///< are known, 1..8

  template <class A>
  void Serialize(A* a) {
    a->Visit("resolution_m", &resolution_m);
    a->Visit("size_m", &size_m);
    a->Visit("min_range_m", &min_range_m);
    a->Visit("max_range_m", &max_range_m);
    a->Visit("noise_base_m", &noise_base_m);
    a->Visit("noise_per_m", &noise_per_m);
    a->Visit("mahalanobis_threshold", &mahalanobis_threshold);
    a->Visit("outlier_variance_m2", &outlier_variance_m2);
    a->Visit("min_variance_m2", &min_variance_m2);
    a->Visit("inpaint_passes", &inpaint_passes);
    a->Visit("inpaint_min_neighbors", &inpaint_min_neighbors);
  }
  void Validate() const;  ///< throws std::invalid_argument naming the field
  /// Cells per side: round(size_m / resolution_m).
  int cells() const;
};

/// What one Update() did; dropped points are counted, never an error.
struct ElevationUpdateStats {
  int points_in{0};
  int points_fused{0};         ///< Kalman updates and first measurements
  int cells_reset{0};          ///< cells replaced by a higher surface
  int points_lower{0};         ///< much lower than their cell: variance inflated, not fused
  int points_invalid{0};       ///< NaN or infinite coordinates
  int points_out_of_range{0};  ///< closer than min_range_m or farther than max_range_m
  int points_off_map{0};       ///< outside the current window
};

class ElevationMap {
 public:
  /// @throws std::invalid_argument from params.Validate().
  explicit ElevationMap(const ElevationMapParams& params);

  const ElevationMapParams& params() const { return params_; }
  int cells() const { return n_; }
  /// Lower-left corner of the window (a multiple of the resolution).
  Eigen::Vector2d origin_W() const;
  /// Centre of the window.
  Eigen::Vector2d center_W() const;

  /// Re-centres the window on p_W (snapped to the cell grid); cells that leave the window are
  /// forgotten, cells that stay keep their data. Cost O(N·shift), no copy. Non-finite p_W is
  /// ignored (the map stays where it is).
  void MoveTo(const Eigen::Vector2d& p_W);

  /// Fuses one cloud of sensor-frame points taken from the sensor pose X_WL.
  ElevationUpdateStats Update(const std::vector<Eigen::Vector3f>& points_L,
                              const Eigen::Isometry3d& X_WL);
  /// Fuses world-frame points measured from the sensor origin p_WS.
  ElevationUpdateStats UpdateWorld(const std::vector<Eigen::Vector3f>& points_W,
                                   const Eigen::Vector3d& p_WS);

  /// Forgets every cell.
  void Clear();

  /// Height and variance at a world point; std::nullopt off the window or without data.
  std::optional<float> HeightAt(const Eigen::Vector2d& p_W) const;
  std::optional<float> VarianceAt(const Eigen::Vector2d& p_W) const;
  /// Height and variance of the cell with global index (gx, gy) (the cell [gx, gx + 1) ×
  /// [gy, gy + 1) × resolution_m); std::nullopt off the window or without data.
  struct Cell {
    float height_m;
    float variance_m2;
  };
  std::optional<Cell> CellAt(long gx, long gy) const;

  /// The window as a GridMap with layers "elevation_m" (NaN = no data), "variance_m2" and
  /// "inpainted" (1 where a hole was filled, else 0).
  nav::GridMap ToGridMap() const;

 private:
  int Slot(long gx, long gy) const;
  void FuseOne(const Eigen::Vector3d& p_W, const Eigen::Vector3d& p_WS,
               ElevationUpdateStats* stats);

  ElevationMapParams params_;
  int n_{0};
  long origin_gx_{0};  ///< global cell index of the window's lower-left cell
  long origin_gy_{0};
  std::vector<float> height_m_;  ///< circular storage, NaN = no data
  std::vector<float> variance_m2_;
};

}  // namespace rover::perception
