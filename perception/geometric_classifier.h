#pragma once
/// The paper's geometric baseline classifier (§VI-A): from the local elevation map,
///  - rock grid number: cells inside a circle around the rover whose local height standard
///    deviation (raw heights in a small window, not detrended, as in the paper) exceeds a
///    threshold;
///  - slope value and slope variance: mean and variance, over the same circle, of the
///    inclinations (degrees) of planes fitted to the heights in a window around each cell;
/// compared with thresholds from a config file (assets/perception/geometric_classifier.json):
///   challenging  if mean slope ≥ challenging_slope_deg, or slope variance ≥
///                challenging_slope_variance_deg2 together with mean slope ≥
///                challenging_min_slope_deg;
///   rocky        else if rock grid number ≥ rocky_rock_cells;
///   flat         otherwise.
/// The complexities are the metrics over their saturation values, clamped to [0, 1].
#include <Eigen/Core>

#include "nav/grid_map.h"
#include "perception/terrain_assessment.h"

namespace rover::perception {

struct GeometricClassifierParams {
  double region_radius_m{5.0};         ///< radius of the circle around the rover, (0, 100] m
  double std_window_m{0.3};            ///< side of the window of the local height std-dev, m
  double rock_std_threshold_m{0.05};   ///< std-dev above which a cell is a rock cell, m
  double slope_window_m{0.5};          ///< side of the window of each plane fit, m
  double rocky_rock_cells{60.0};       ///< rock grid number from which terrain is rocky
  double challenging_slope_deg{12.0};  ///< mean slope from which terrain is challenging
  double challenging_slope_variance_deg2{1e9};  ///< slope variance that, with the next, is
                                                ///< challenging
  double challenging_min_slope_deg{0.0};        ///< mean slope required with the variance rule
  double rock_cells_saturation{800.0};          ///< rock grid number of rock complexity 1
  double slope_saturation_deg{35.0};            ///< mean slope of slope complexity 1
  double min_known_fraction{0.25};  ///< known cells of the circle below which: kNoData, (0, 1]

  template <class A>
  void Serialize(A* a) {
    a->Visit("region_radius_m", &region_radius_m);
    a->Visit("std_window_m", &std_window_m);
    a->Visit("rock_std_threshold_m", &rock_std_threshold_m);
    a->Visit("slope_window_m", &slope_window_m);
    a->Visit("rocky_rock_cells", &rocky_rock_cells);
    a->Visit("challenging_slope_deg", &challenging_slope_deg);
    a->Visit("challenging_slope_variance_deg2", &challenging_slope_variance_deg2);
    a->Visit("challenging_min_slope_deg", &challenging_min_slope_deg);
    a->Visit("rock_cells_saturation", &rock_cells_saturation);
    a->Visit("slope_saturation_deg", &slope_saturation_deg);
    a->Visit("min_known_fraction", &min_known_fraction);
  }
  void Validate() const;  ///< throws std::invalid_argument naming the field
};

/// The paper's Table I columns for one rover position.
struct GeometricMetrics {
  int rock_cells{0};                ///< rock grid number
  double mean_slope_deg{0.0};       ///< slope value
  double slope_variance_deg2{0.0};  ///< slope variance
  int region_cells{0};              ///< cells of the circle inside the map
  int known_cells{0};               ///< of which had a height and a plane fit

  template <class A>
  void Serialize(A* a) {
    a->Visit("rock_cells", &rock_cells);
    a->Visit("mean_slope_deg", &mean_slope_deg);
    a->Visit("slope_variance_deg2", &slope_variance_deg2);
    a->Visit("region_cells", &region_cells);
    a->Visit("known_cells", &known_cells);
  }
};

struct GeometricClassification {
  ClassifierResult result;   ///< the assessment (source "geometric") or kNoData
  GeometricMetrics metrics;  ///< always filled, also when the result is an error
};

/// Classifies the terrain around p_WR from the "elevation_m" layer of `elevation`.
/// kNoData when p_WR is not finite, off the map, or fewer than min_known_fraction of the
/// circle's cells are known.
/// @throws std::invalid_argument from params.Validate().
GeometricClassification ClassifyGeometric(const nav::GridMap& elevation,
                                          const Eigen::Vector2d& p_WR,
                                          const GeometricClassifierParams& params);

/// The decision rule alone, on given metrics.
TerrainAssessment AssessGeometricMetrics(const GeometricMetrics& metrics,
                                         const GeometricClassifierParams& params);

}  // namespace rover::perception
