#pragma once
/// Every navigation parameter in one struct, as a run's JSON config holds them ("nav": {...}).
/// The rover-dependent fields (A* inflation = half-width, curvature limits = 1 / minimum turn
/// radius) are filled by tools/ from the rover model before a config file overrides them;
/// ApplyRoverLimits() does that in one place.
#include "nav/efficient_mode.h"
#include "nav/grid_mode.h"
#include "nav/map_server.h"
#include "nav/mode_manager.h"
#include "nav/validate.h"
#include "nav/waypoints.h"

namespace rover::nav {

struct NavParams {
  EfficientModeParams efficient;
  GridModeParams safe = SafeModeDefaults();
  GridModeParams conservative = ConservativeModeDefaults();
  ModeManagerParams manager;
  MapServerParams map_server;
  WaypointParams waypoints;

  template <class A>
  void Serialize(A* a) {
    a->Visit("efficient", &efficient);
    a->Visit("safe", &safe);
    a->Visit("conservative", &conservative);
    a->Visit("manager", &manager);
    a->Visit("map_server", &map_server);
    a->Visit("waypoints", &waypoints);
  }
  /// Names the full field path ("safe.astar.cost_weight: must be in [0, 100], got -1").
  void Validate() const {
    ValidateNested("efficient", efficient);
    ValidateNested("safe", safe);
    ValidateNested("conservative", conservative);
    ValidateNested("manager", manager);
    ValidateNested("map_server", map_server);
    ValidateNested("waypoints", waypoints);
  }
};

/// The rover's geometry as navigation needs it (from the rover model, in tools/).
struct RoverLimits {
  double half_width_m{0.6};       ///< footprint half-width (A* inflation, path checks)
  double min_turn_radius_m{2.0};  ///< minimum turn radius (curve bound, pursuit clamp)
};

/// Writes the rover-dependent fields of `params` from `rover`: A* inflation radii, the map
/// server's path-check radius, the efficient curve's turn radius and every pure-pursuit
/// curvature clamp.
inline void ApplyRoverLimits(const RoverLimits& rover, NavParams* params) {
  const double k = 1.0 / rover.min_turn_radius_m;
  params->efficient.curve.min_turn_radius_m = rover.min_turn_radius_m;
  params->efficient.pursuit.max_curvature_per_m = k;
  for (GridModeParams* g : {&params->safe, &params->conservative}) {
    g->astar.inflation_radius_m = rover.half_width_m;
    g->pursuit.max_curvature_per_m = k;
  }
  params->map_server.check_radius_m = rover.half_width_m;
}

}  // namespace rover::nav
