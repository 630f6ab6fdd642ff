#include "nav/route_view.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "nav/validate.h"

namespace rover::nav {

void RouteViewParams::Validate() const {
  CheckRange("ahead_m", ahead_m, 0.5, 100.0);
  CheckRange("near_m", near_m, 0.0, 50.0);
  CheckThat(near_m < ahead_m, "near_m", "must be < ahead_m");
  CheckRange("step_m", step_m, 0.05, 10.0);
  CheckRange("max_pan_rad", max_pan_rad, 0.0, std::numbers::pi);
  CheckRange("pan_margin_rad", pan_margin_rad, 0.0, 0.5);
}

Path2 RouteAhead(const Eigen::Vector2d& p_W, const std::vector<Eigen::Vector2d>& waypoints_W,
                 int next, double ahead_m) {
  Path2 route{p_W};
  double left = ahead_m;
  for (int i = std::max(0, next); i < static_cast<int>(waypoints_W.size()) && left > 0.0; ++i) {
    const Eigen::Vector2d d = waypoints_W[i] - route.back();
    const double len = d.norm();
    if (len < 1e-9) continue;
    if (len >= left) {
      route.push_back(route.back() + d * (left / len));
      break;
    }
    route.push_back(waypoints_W[i]);
    left -= len;
  }
  return route;
}

namespace {
// Calls visit(d) with the offset d from p_W of each route point from near_m to ahead_m along
// route_W (every step_m), but those nearer p_W than near_m (the route doubling back under the
// mast); visit returns false to stop. Returns false when it was stopped.
template <class Visit>
bool ForRoutePointsInView(const Eigen::Vector2d& p_W, const Path2& route_W,
                          const RouteViewParams& params, Visit visit) {
  const double end = std::min(PathLength(route_W), params.ahead_m) + 1e-9;
  for (double s = params.near_m; s <= end; s += params.step_m) {
    const Eigen::Vector2d d = PointAtArcLength(route_W, s) - p_W;
    if (d.norm() < params.near_m) continue;
    if (!visit(d)) return false;
  }
  return true;
}
}  // namespace

bool WedgeCoversRoute(const ViewWedge& view, const Path2& route_W, const RouteViewParams& params) {
  if (!params.enabled) return true;
  const double half_fov = 0.5 * view.horizontal_fov_rad;
  return ForRoutePointsInView(view.p_W, route_W, params, [&](const Eigen::Vector2d& d) {
    const double off =
        std::remainder(std::atan2(d.y(), d.x()) - view.yaw_rad, 2.0 * std::numbers::pi);
    return d.norm() <= view.max_range_m && std::abs(off) <= half_fov;
  });
}

double AimAtRoute(const Eigen::Vector2d& p_W, double body_yaw_rad, double horizontal_fov_rad,
                  const Path2& route_W, const RouteViewParams& params) {
  if (!params.enabled || !params.aim_camera) return 0.0;
  // bearings off the body's heading, unwrapped along the route so that a route passing behind
  // the rover spans more than π rather than jumping from +π to −π
  bool any = false;
  double prev = 0.0, lo = 0.0, hi = 0.0;
  ForRoutePointsInView(p_W, route_W, params, [&](const Eigen::Vector2d& d) {
    const double raw = std::atan2(d.y(), d.x()) - body_yaw_rad;
    const double off = any ? prev + std::remainder(raw - prev, 2.0 * std::numbers::pi)
                           : std::remainder(raw, 2.0 * std::numbers::pi);
    lo = any ? std::min(lo, off) : off;
    hi = any ? std::max(hi, off) : off;
    prev = off;
    any = true;
    return true;
  });
  if (!any) return 0.0;
  const double half = std::max(0.0, 0.5 * horizontal_fov_rad - params.pan_margin_rad);
  double pan = 0.0;
  if (hi - lo > 2.0 * half)
    pan = 0.5 * (lo + hi);  // wider than the view: centred
  else if (hi > half)
    pan = hi - half;  // just far enough left to hold its left end
  else if (lo < -half)
    pan = lo + half;
  pan = std::remainder(pan, 2.0 * std::numbers::pi);
  return std::clamp(pan, -params.max_pan_rad, params.max_pan_rad);
}

}  // namespace rover::nav
