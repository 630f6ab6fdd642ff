#pragma once
/// Waypoint initialisation before a mission (the paper's §IV-A): manual (from the scene) or
/// automatic from a "satellite" elevation map — coarse (~1 m), smoothed, so that rocks smaller
/// than about a metre vanish into the relief as they do from orbit — with a slope cost, a
/// cost-minimising A* from start to goal, and waypoints every 15–20 m along the route.
///
/// Orbital maps miss what the rover will meet (Perseverance once drove 759 m against a 520 m
/// plan); the local modes are there to cope.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "nav/astar.h"
#include "nav/grid_map.h"
#include "nav/path.h"
#include "nav/traversal_cost.h"

namespace rover::nav {

/// How the orbiter sees the terrain. Lengths in metres.
struct SatelliteMapParams {
  double resolution_m{1.0};  ///< ground sample distance, 0.1..50 m
  double blur_sigma_m{1.0};  ///< Gaussian point-spread of the instrument, 0..50 m

  template <class A>
  void Serialize(A* a) {
    a->Visit("resolution_m", &resolution_m);
    a->Visit("blur_sigma_m", &blur_sigma_m);
  }
  void Validate() const;
};

/// The satellite view of a fine elevation map (layer `elevation_layer`, NaN = no data): block
/// means at resolution_m over the same extent (partial border blocks included), then a
/// NaN-aware Gaussian blur. Output layer "elevation_m".
GridMap MakeSatelliteMap(const GridMap& elevation, const std::string& elevation_layer,
                         const SatelliteMapParams& params);

struct WaypointParams {
  SatelliteMapParams satellite;
  /// Slope cost on the satellite map; the step term off (0) because a smoothed 1 m map has no
  /// steps the slope does not already see.
  TraversalCostParams cost{
      .max_slope_deg = 20.0, .max_step_m = 0.0, .slope_baseline_m = 3.0, .step_window_m = 0.0};
  /// The route search: cost-weighted, unknown cells costly but passable.
  AStarParams search{.cost_model = CostModel::kCostWeighted,
                     .cost_weight = 4.0,
                     .unknown_policy = UnknownPolicy::kCost,
                     .unknown_cost = 60.0,
                     .straddle = {}};
  double min_spacing_m{15.0};  ///< waypoints along the route no closer than this … 1..1000
  double max_spacing_m{20.0};  ///< … and no further apart than this (≥ min_spacing_m)

  template <class A>
  void Serialize(A* a) {
    a->Visit("satellite", &satellite);
    a->Visit("cost", &cost);
    a->Visit("search", &search);
    a->Visit("min_spacing_m", &min_spacing_m);
    a->Visit("max_spacing_m", &max_spacing_m);
  }
  void Validate() const;  ///< nested fields are named "search.cost_weight" etc.
};

struct WaypointPlan {
  PlanStatus status{PlanStatus::kNoPath};
  std::vector<Eigen::Vector2d> waypoints_W;  ///< in order, the goal last (empty unless kFound)
  Path2 route_W;                             ///< the cost-minimising route on the satellite map
  double route_length_m{0.0};
  double route_cost{0.0};
  GridMap satellite;  ///< layers "elevation_m" and "cost"
};

/// Automatic waypoints from a fine elevation map.
WaypointPlan PlanWaypoints(const GridMap& elevation, const std::string& elevation_layer,
                           const Eigen::Vector2d& start_W, const Eigen::Vector2d& goal_W,
                           const WaypointParams& params);

/// Points along `route_W` at equal arc-length spacing s = L / ceil(L / max_spacing_m), the start
/// excluded and the route end included. Always s ≤ max_spacing_m; s ≥ min_spacing_m too once
/// L ≥ min·max / (max − min) (60 m for 15–20 m; a shorter route may get closer waypoints, since
/// e.g. 25 m cannot be cut into 15–20 m pieces). @pre 0 < min_spacing_m <= max_spacing_m.
std::vector<Eigen::Vector2d> WaypointsAlong(const Path2& route_W, double min_spacing_m,
                                            double max_spacing_m);

/// Manual waypoints from a scene: its waypoints in order, then the goal (not repeated when the
/// last waypoint already is the goal).
std::vector<Eigen::Vector2d> ManualWaypoints(const std::vector<Eigen::Vector2d>& waypoints_W,
                                             const Eigen::Vector2d& goal_W);

}  // namespace rover::nav
