#pragma once
/// The oracle terrain classifier: the scene's ground truth over the camera's view, for ablations,
/// for labelling training images and for scoring the other classifiers along a route.
///
/// The view is the visible ground footprint of a pinhole camera (no roll): the cells whose centre,
/// at its real elevation (so uphill ground stays in view longer), projects inside the image
/// rectangle, between min_range_m and max_range_m horizontally. Occlusion by relief is ignored.
/// Each cell counts with its image area, the solid angle A·Δz/r³ of a level cell of area A seen
/// from height Δz at slant range r, so the oracle weighs the ground as the picture does.
///  - terrain: the class (the "ground_class" layer, values 0 flat, 1 rocky, 2 challenging) with
///    the largest weight;
///  - rock_complexity: the weighted rock cover of the view ("rock_cover" layer, fraction of each
///    cell under rock footprints) over rock_cover_saturation, clamped to 1;
///  - slope_complexity: the weighted mean ground slope ("elevation_m", central differences) over
///    slope_saturation_deg, clamped to 1.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <numbers>
#include <string>

#include "nav/grid_map.h"
#include "perception/terrain_assessment.h"

namespace rover::perception {

inline constexpr const char* kGroundClassLayer = "ground_class";
inline constexpr const char* kRockCoverLayer = "rock_cover";
inline constexpr const char* kElevationLayer = "elevation_m";

/// Where the camera is and how it sees, as plain numbers (sim's camera model stays in sim/).
struct CameraView {
  Eigen::Vector2d p_WC{0.0, 0.0};  ///< optical centre projected on the ground plane, m
  double yaw_rad{0.0};             ///< heading of the optical axis, about +z from +x
  double height_m{1.85};           ///< optical centre above the ground under it, (0, 100] m
  double pitch_down_rad{20.0 * std::numbers::pi / 180.0};      ///< optical axis below the horizon
  double horizontal_fov_rad{70.0 * std::numbers::pi / 180.0};  ///< full horizontal FOV
  double vertical_fov_rad{54.9 * std::numbers::pi / 180.0};    ///< full vertical FOV
  void Validate() const;  ///< throws std::invalid_argument naming the field
};

struct OracleParams {
  double max_range_m{25.0};            ///< ground farther (horizontally) is not scored, (0, 1000]
  double min_range_m{0.5};             ///< nearer cells are not scored (under the mast), [0, max)
  double rock_cover_saturation{0.10};  ///< rock cover of rock complexity 1, (0, 1]
  double slope_saturation_deg{40.0};   ///< mean slope of slope complexity 1, (0, 90]

  template <class A>
  void Serialize(A* a) {
    a->Visit("max_range_m", &max_range_m);
    a->Visit("min_range_m", &min_range_m);
    a->Visit("rock_cover_saturation", &rock_cover_saturation);
    a->Visit("slope_saturation_deg", &slope_saturation_deg);
  }
  void Validate() const;  ///< throws std::invalid_argument naming the field
};

/// The ground truth over one view, with the statistics it came from.
struct OracleClassification {
  ClassifierResult result;  ///< source "oracle"; kNoData when no cell is in view
  std::array<double, 3> class_fraction{0, 0, 0};  ///< image-area share of flat, rocky, challenging
  double rock_cover{0.0};                         ///< weighted rock cover of the view, 0..1
  double mean_slope_deg{0.0};                     ///< weighted mean ground slope
  int cells{0};                                   ///< cells in the footprint
};

/// @pre `scene` has the layers "ground_class", "elevation_m" and "rock_cover".
/// @throws std::invalid_argument for a missing layer or invalid view/params.
OracleClassification ClassifyOracle(const nav::GridMap& scene, const CameraView& view,
                                    const OracleParams& params = {});

}  // namespace rover::perception
