#include "nav/efficient_guard.h"

#include "nav/validate.h"

namespace rover::nav {

void EfficientGuardParams::Validate() const {
  CheckRange("blocking_cost", blocking_cost, 1.0, 100.0);
  CheckRange("radius_m", radius_m, 0.0, 20.0);
  CheckRange("ahead_m", ahead_m, 1.0, 500.0);
}

GuardCheck CheckBlindPath(const MapServer& server, const Path2& path_W,
                          const EfficientGuardParams& params) {
  const PathCheck check = server.CheckPath(path_W, params.blocking_cost, params.radius_m);
  GuardCheck out;
  out.max_cost = check.max_cost;
  out.blocked = check.collision && check.first_blocked_arc_m <= params.ahead_m;
  out.arc_m = check.collision ? check.first_blocked_arc_m : 0.0;
  return out;
}

GuardCheck CheckStepDownPath(const MapServer& server, const Eigen::Isometry2d& X_WR,
                             const Eigen::Vector2d& waypoint_W, const CurvePathParams& curve,
                             const EfficientGuardParams& params) {
  return CheckBlindPath(server, CurvePathToWaypoint(X_WR, waypoint_W, curve).path_W, params);
}

}  // namespace rover::nav
