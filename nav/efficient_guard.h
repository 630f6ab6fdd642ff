#pragma once
/// The efficient mode's guard. The efficient mode is blind: it drives its B-spline through
/// whatever lies on it. The map server knows what the other modes mapped, so the mode manager
/// keeps the rover out of the blind mode while that map shows a rock on its path: a step down to
/// the efficient mode whose curve from the pose to the waypoint crosses one goes to the safe mode
/// instead (or stays there), and the efficient mode whose path comes to cross one (a new
/// waypoint's curve, cells mapped before the step down) hands over to the safe mode
/// (SwitchReason::kPathBlocked, nav/mode_manager.h). The paper switches on the class alone.
#include <Eigen/Geometry>

#include "nav/bspline.h"
#include "nav/map_server.h"
#include "nav/path.h"

namespace rover::nav {

struct EfficientGuardParams {
  bool enabled{true};
  /// A known cell at or above this cost on the path blocks it, 1..100: 99 is the straddle level
  /// ("a wheel must not touch this"), which a blind path does not keep between its wheels.
  double blocking_cost{99.0};
  /// Cells within this distance of the path count, 0..20 m; the rover's half-width (filled from
  /// the rover model, nav/nav_params.h ApplyRoverLimits).
  double radius_m{0.6};
  double ahead_m{30.0};  ///< the length of path checked from its start, 1..500 m

  template <class A>
  void Serialize(A* a) {
    a->Visit("enabled", &enabled);
    a->Visit("blocking_cost", &blocking_cost);
    a->Visit("radius_m", &radius_m);
    a->Visit("ahead_m", &ahead_m);
  }
  void Validate() const;  ///< throws std::invalid_argument naming the field
};

struct GuardCheck {
  bool blocked{false};
  double arc_m{0.0};             ///< arc length from the path's start to the first blocking cell
  double max_cost{kUnknownCost};  ///< largest known cost met along the path
};

/// `path_W` (from the rover on) against the map server's costmap: blocked when a known cell of
/// cost ≥ blocking_cost lies within radius_m of it within ahead_m of its start.
GuardCheck CheckBlindPath(const MapServer& server, const Path2& path_W,
                          const EfficientGuardParams& params);

/// The curve the efficient mode would drive from X_WR to waypoint_W (CurvePathToWaypoint),
/// checked as CheckBlindPath().
GuardCheck CheckStepDownPath(const MapServer& server, const Eigen::Isometry2d& X_WR,
                             const Eigen::Vector2d& waypoint_W, const CurvePathParams& curve,
                             const EfficientGuardParams& params);

}  // namespace rover::nav
