#pragma once
/// Geometric traversal cost of an elevation grid (slope and step height against the rover's
/// limits), for the truth costmap and the satellite map. Perception's elevation costmap for the
/// conservative mode is its own (perception/); this one works on any nav::GridMap.
#include <string>

#include "nav/grid_map.h"

namespace rover::nav {

/// Tuning for AddTraversalCost(). Angles in degrees (as named), lengths in metres.
struct TraversalCostParams {
  double max_slope_deg{25.0};    ///< slope at which a cell becomes lethal, 1..89
  double max_step_m{0.3};        ///< height step within the window that is lethal, 0 = ignored
  double slope_baseline_m{1.0};  ///< slope by central differences over this length, ≥ 2 cells
  double step_window_m{0.5};     ///< radius of the step-height neighbourhood, 0..10 m
  double cost_exponent{1.0};     ///< cost = 99·ratio^exponent below the limit, 0.2..5

  template <class A>
  void Serialize(A* a) {
    a->Visit("max_slope_deg", &max_slope_deg);
    a->Visit("max_step_m", &max_step_m);
    a->Visit("slope_baseline_m", &slope_baseline_m);
    a->Visit("step_window_m", &step_window_m);
    a->Visit("cost_exponent", &cost_exponent);
  }
  void Validate() const;  ///< throws std::invalid_argument naming the field
};

/// Adds (or resets) `cost_layer`: ratio = max(slope / max_slope, step / max_step) where step is
/// the largest |Δh| to a cell within step_window_m; cost 100 (lethal) when ratio ≥ 1, else
/// 99·ratio^cost_exponent. A NaN elevation gives kUnknownCost; NaN neighbours are skipped (a
/// slope needs both neighbours on an axis, else that axis uses a one-sided difference).
/// @pre map has `elevation_layer`; params valid.
void AddTraversalCost(GridMap* map, const std::string& elevation_layer,
                      const std::string& cost_layer, const TraversalCostParams& params);

}  // namespace rover::nav
