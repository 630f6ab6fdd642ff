#pragma once
/// Traversal cost of an elevation map for the conservative mode (the paper's §III-E, after the
/// geometric traversability filters of Wermelinger et al. 2016 used with elevation_mapping):
/// per cell
///  - slope: inclination of the least-squares plane over a window the size of the rover's
///    footprint (the shorter side);
///  - step: the spread (max − min) of the heights about that plane within a wheel-sized window,
///    i.e. the tallest edge a wheel meets there, free of the slope's own rise;
///  - roughness: the rms residual of a plane fitted over a wheel-sized window (roughness_window_m;
///    as elevation_mapping's roughness filter uses a small radius): over the whole footprint the
///    residual of a rolling relief or of one climbable rock would count the same ground twice,
///    once as slope and once as roughness, and marks metres around every rock lethal.
/// A cell is lethal (100) when any of them exceeds the rover's limit; otherwise
///   cost = 98 · (w_s·slope/max_slope + w_t·step/max_step + w_r·rough/max_rough) / (w_s+w_t+w_r),
/// which grows strictly with each term and stays below 98 (99 is the straddle level, see
/// body_clearance_m). Cells without a height, or whose
/// footprint window holds too few heights, are unknown (−1).
#include "nav/grid_map.h"
#include "perception/rover_limits.h"

namespace rover::perception {

/// The cost of a cell only a wheel must not touch (a straddle obstacle); ordinary costs stay ≤ 98.
inline constexpr float kStraddleCost = 99.0f;

struct TraversabilityCostParams {
  RoverLimits limits;              ///< max slope / step and the footprint for the plane fit
  double max_roughness_m{0.15};    ///< rms residual of the footprint plane that is lethal, (0, 2] m
  double step_window_m{0.5};       ///< side of the window for the step height, [0, 5] m: half a
                                   ///< wheel diameter, so a rock's whole sloping flank is one step
                                   ///< (0.25 m saw 0.30 m of a 0.34 m rock)
  double roughness_window_m{0.8};  ///< side of the roughness plane's window (a wheel diameter),
                                   ///< [0.1, 10] m; 0.1 m grids need ≥ 3 cells
  double slope_weight{0.5};        ///< weight of slope / max_slope in the cost, ≥ 0
  double step_weight{0.3};         ///< weight of step / max_step, ≥ 0
  double roughness_weight{0.2};    ///< weight of roughness / max_roughness, ≥ 0
  double min_known_fraction{0.3};  ///< fraction of the footprint window that must be known, (0, 1]
  /// 0 = off. Else a cell lethal by its step alone, with a step no higher than this (the belly's
  /// clearance), gets kStraddleCost instead of 100: the rover may pass it between its wheel
  /// tracks (nav/straddle.h). Must then exceed limits.max_step_m, ≤ 5 m.
  double body_clearance_m{0.0};

  template <class A>
  void Serialize(A* a) {
    a->Visit("limits", &limits);
    a->Visit("max_roughness_m", &max_roughness_m);
    a->Visit("step_window_m", &step_window_m);
    a->Visit("roughness_window_m", &roughness_window_m);
    a->Visit("slope_weight", &slope_weight);
    a->Visit("step_weight", &step_weight);
    a->Visit("roughness_weight", &roughness_weight);
    a->Visit("min_known_fraction", &min_known_fraction);
    a->Visit("body_clearance_m", &body_clearance_m);
  }
  void Validate() const;  ///< throws std::invalid_argument naming the field
};

/// Adds the layers "slope_rad", "step_m", "roughness_m" (NaN where unknown) and "cost"
/// (0..100, −1 unknown) to a copy of `elevation`, computed from its "elevation_m" layer.
/// @throws std::invalid_argument from params.Validate(); std::out_of_range without "elevation_m".
nav::GridMap ComputeTraversabilityCost(const nav::GridMap& elevation,
                                       const TraversabilityCostParams& params);

/// The cost formula alone (for one cell): lethal when a value exceeds its limit.
/// @pre the values are finite and ≥ 0.
float TraversabilityCost(double slope_rad, double step_m, double roughness_m,
                         const TraversabilityCostParams& params);

}  // namespace rover::perception
