#pragma once
/// Every navigation parameter in one struct, as a run's JSON config holds them ("nav": {...}).
/// The rover-dependent fields (A* inflation = half-width, curvature limits = 1 / minimum turn
/// radius) are filled by tools/ from the rover model before a config file overrides them;
/// ApplyRoverLimits() does that in one place.
#include <algorithm>
#include <cmath>

#include "nav/efficient_mode.h"
#include "nav/grid_mode.h"
#include "nav/map_server.h"
#include "nav/mode_manager.h"
#include "nav/trail.h"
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
  TrailParams trail;  ///< the way the rover came (GridModeParams::retreat_m)

  template <class A>
  void Serialize(A* a) {
    a->Visit("efficient", &efficient);
    a->Visit("safe", &safe);
    a->Visit("conservative", &conservative);
    a->Visit("manager", &manager);
    a->Visit("map_server", &map_server);
    a->Visit("waypoints", &waypoints);
    a->Visit("trail", &trail);
  }
  /// Names the full field path ("safe.astar.cost_weight: must be in [0, 100], got -1").
  void Validate() const {
    ValidateNested("efficient", efficient);
    ValidateNested("safe", safe);
    ValidateNested("conservative", conservative);
    ValidateNested("manager", manager);
    ValidateNested("map_server", map_server);
    ValidateNested("waypoints", waypoints);
    ValidateNested("trail", trail);
  }
};

/// The rover's geometry and limits as navigation needs them (from the rover model, in tools/).
struct RoverLimits {
  double half_width_m{0.6};        ///< footprint half-width (A* inflation, path checks), > 0
  double min_turn_radius_m{0.0};   ///< steering's own minimum turn radius (0: point turns)
  double max_yaw_rate_radps{0.6};  ///< yaw-rate clamp: at speed v the radius is ≥ v / this
  double track_m{1.0};             ///< distance between the wheel tracks (straddling), > 0
  double wheel_width_m{0.2};       ///< width of a wheel track (straddling), > 0
  double length_m{1.2};            ///< footprint length (straddling), > 0
};

/// The turn radius a mode driving at speed_mps can hold: max(min_turn_radius_m, v / ω_max),
/// never below 1 cm.
inline double TurnRadiusAt(const RoverLimits& rover, double speed_mps) {
  return std::max({rover.min_turn_radius_m, speed_mps / rover.max_yaw_rate_radps, 0.01});
}

/// Heading error beyond which a grid mode turns a skid-steered rover on the spot.
inline constexpr double kRotateInPlaceMinAngleRad = 0.785398;

/// Writes the rover-dependent fields of `params` from `rover`: A* inflation radii and the map
/// server's path-check radius (half-width less the coarsest planning cell, planning_cell_m) and the
/// efficient guard's (the footprint's circumscribed radius); each
/// mode's curvature clamps and the efficient curve's radius (TurnRadiusAt the mode's speed); the
/// grid modes' turn on the spot for a rover with min_turn_radius_m 0.
inline void ApplyRoverLimits(const RoverLimits& rover, NavParams* params,
                             double planning_cell_m = 0.5) {
  const double r_eff = TurnRadiusAt(rover, params->efficient.speed_mps);
  params->efficient.curve.min_turn_radius_m = r_eff;
  params->efficient.pursuit.max_curvature_per_m = 1.0 / r_eff;
  for (GridModeParams* g : {&params->safe, &params->conservative}) {
    g->astar.inflation_radius_m = rover.half_width_m;
    g->astar.straddle.track_m = rover.track_m;
    g->astar.straddle.wheel_width_m = rover.wheel_width_m;
    g->astar.straddle.length_m = rover.length_m;
    g->pursuit.max_curvature_per_m = 1.0 / TurnRadiusAt(rover, g->speed_mps);
    // a rover that turns on the spot does so where the planned path turns sharply (Nav2 RPP's
    // rotate_to_heading, 45°): an arc would swing its wheels off the tracks the planner checked
    if (rover.min_turn_radius_m <= 0.0) {
      g->pursuit.rotate_min_angle_rad = kRotateInPlaceMinAngleRad;
      g->pursuit.rotate_yaw_rate_radps = std::min(0.3, rover.max_yaw_rate_radps);
    }
  }
  // the planners keep half_width_m between cell centres; the path check walks the continuous
  // path, so it looks one coarsest planning cell less far around it: a path found clear is then
  // never flagged for its discretisation alone, only for what was mapped since
  params->map_server.check_radius_m = std::max(0.0, rover.half_width_m - planning_cell_m);
  // the blind path is checked over the whole footprint, whichever way the rover turns on it: its
  // points are the rover's centre and its corner wheels sit the circumscribed radius from it (the
  // half-width alone missed mapped rock 14251 under a rear wheel 1.9 m out, mixed multi seed 8).
  // Mixed multi seeds 1-10 went 9/10 with no hazard (701 s) against 8/10 (678 s), Gale 10/10 at
  // 561 s against 533 s: the guard holds more step downs
  params->manager.efficient_guard.radius_m = std::hypot(rover.half_width_m, 0.5 * rover.length_m);
}

}  // namespace rover::nav
