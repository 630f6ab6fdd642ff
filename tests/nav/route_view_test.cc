#include "nav/route_view.h"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

using rover::nav::AimAtRoute;
using rover::nav::Path2;
using rover::nav::RouteAhead;
using rover::nav::RouteViewParams;
using rover::nav::ViewWedge;
using rover::nav::WedgeCoversRoute;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

ViewWedge FacingX() {
  ViewWedge w;
  w.p_W = {0.0, 0.0};
  w.yaw_rad = 0.0;
  w.horizontal_fov_rad = 70.0 * kDeg;
  w.max_range_m = 25.0;
  return w;
}
}  // namespace

TEST_CASE("RouteAhead follows the waypoints from the next one and cuts the route at its length") {
  const std::vector<Eigen::Vector2d> wps = {{-50.0, 0.0}, {5.0, 0.0}, {5.0, 20.0}};
  const Path2 r = RouteAhead({0.0, 0.0}, wps, /*next=*/1, 12.0);
  REQUIRE(r.size() == 3);
  CHECK(r[1].x() == doctest::Approx(5.0));
  CHECK(r[2].x() == doctest::Approx(5.0));
  CHECK(r[2].y() == doctest::Approx(7.0));  // 5 m to the waypoint, then 7 m up the next leg
  CHECK(rover::nav::PathLength(r) == doctest::Approx(12.0));
  // past the last waypoint: the route ends there
  CHECK(RouteAhead({0.0, 0.0}, wps, 3, 12.0).size() == 1);
  CHECK(rover::nav::PathLength(RouteAhead({0.0, 0.0}, {{3.0, 4.0}}, 0, 12.0)) ==
        doctest::Approx(5.0));
}

TEST_CASE("A route inside the half field of view is covered; one leaving it is not") {
  const RouteViewParams p;  // 2..12 m ahead
  const ViewWedge w = FacingX();
  // straight ahead, and 30° off (inside the 35° half FOV)
  CHECK(WedgeCoversRoute(w, {{0.0, 0.0}, {20.0, 0.0}}, p));
  const Eigen::Vector2d d30(std::cos(30.0 * kDeg), std::sin(30.0 * kDeg));
  CHECK(WedgeCoversRoute(w, {{0.0, 0.0}, 20.0 * d30}, p));
  // 40° off: outside
  const Eigen::Vector2d d40(std::cos(40.0 * kDeg), std::sin(40.0 * kDeg));
  CHECK_FALSE(WedgeCoversRoute(w, {{0.0, 0.0}, 20.0 * d40}, p));
  // behind the rover (the Gale seed 1 case: the waypoint lies back the way it faced away from)
  CHECK_FALSE(WedgeCoversRoute(w, {{0.0, 0.0}, {-20.0, 0.0}}, p));
  // ahead for 5 m, then a right-angle turn: 3.6 m up the new leg the route is 35.8° off the axis
  CHECK_FALSE(WedgeCoversRoute(w, {{0.0, 0.0}, {5.0, 0.0}, {5.0, 20.0}}, p));
  // a right-angle turn 8 m ahead stays inside up to 12 m (26.6° at (8, 4))
  CHECK(WedgeCoversRoute(w, {{0.0, 0.0}, {8.0, 0.0}, {8.0, 20.0}}, p));
  // the same turn beyond ahead_m does not matter
  CHECK(WedgeCoversRoute(w, {{0.0, 0.0}, {13.0, 0.0}, {13.0, 20.0}}, p));
}

TEST_CASE("Route ground under the mast and a short route need not be in view") {
  RouteViewParams p;
  p.near_m = 2.0;
  const ViewWedge w = FacingX();
  // a sharp jog within 2 m of the camera, then straight ahead
  CHECK(WedgeCoversRoute(w, {{0.0, 0.0}, {0.0, 1.0}, {1.0, 1.0}, {15.0, 1.0}}, p));
  // a route of 1 m (the goal just ahead) has nothing to check
  CHECK(WedgeCoversRoute(w, {{0.0, 0.0}, {0.0, -1.0}}, p));
  // ground beyond the camera's range is not seen
  ViewWedge shortsighted = w;
  shortsighted.max_range_m = 6.0;
  CHECK_FALSE(WedgeCoversRoute(shortsighted, {{0.0, 0.0}, {20.0, 0.0}}, p));
  // disabled: everything counts as seen
  p.enabled = false;
  CHECK(WedgeCoversRoute(w, {{0.0, 0.0}, {-20.0, 0.0}}, p));
}

TEST_CASE("RouteViewParams::Validate names the field and its range") {
  RouteViewParams p;
  p.step_m = 0.0;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("step_m: must be in [0.05, 10]"),
                       std::invalid_argument);
  p = {};
  p.near_m = 20.0;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("near_m"), std::invalid_argument);
  p = {};
  p.max_pan_rad = 4.0;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("max_pan_rad: must be in [0, 3.14"),
                       std::invalid_argument);
}

TEST_CASE("The mast pans only as far as brings the route inside the view, margin in from its edge") {
  const RouteViewParams p;  // 2..12 m ahead, pan up to 90°, 0.087 rad in from the edge
  const double fov = 70.0 * kDeg;
  const double half = 0.5 * fov - p.pan_margin_rad;  // 30.0°
  const ViewWedge fixed = FacingX();
  // straight ahead, and a leg 20° off: in view along the body, no pan
  CHECK(AimAtRoute({0.0, 0.0}, 0.0, fov, {{0.0, 0.0}, {20.0, 0.0}}, p) == 0.0);
  const Eigen::Vector2d d20(std::cos(20.0 * kDeg), std::sin(20.0 * kDeg));
  CHECK(AimAtRoute({0.0, 0.0}, 0.0, fov, {{0.0, 0.0}, 20.0 * d20}, p) == 0.0);
  // a leg 50° to the left: the fixed camera misses it; the pan brings it 30° off the axis
  const Eigen::Vector2d d50(std::cos(50.0 * kDeg), std::sin(50.0 * kDeg));
  const Path2 left{{0.0, 0.0}, 20.0 * d50};
  CHECK_FALSE(WedgeCoversRoute(fixed, left, p));
  const double pan = AimAtRoute({0.0, 0.0}, 0.0, fov, left, p);
  CHECK(pan == doctest::Approx(50.0 * kDeg - half));
  ViewWedge panned = fixed;
  panned.yaw_rad = pan;
  CHECK(WedgeCoversRoute(panned, left, p));
  // the body's heading counts: facing 30° to the left, the same leg is 20° off, in view
  CHECK(AimAtRoute({0.0, 0.0}, 30.0 * kDeg, fov, left, p) == 0.0);
  // a right-angle turn 5 m ahead: bearings from 0° (2 m out) to atan(7 / 5) = 54.46° (12 m
  // out); the pan holds the far end 30° left of the axis, and its wedge holds both ends
  const Path2 turn{{0.0, 0.0}, {5.0, 0.0}, {5.0, 20.0}};
  CHECK_FALSE(WedgeCoversRoute(fixed, turn, p));
  const double turn_pan = AimAtRoute({0.0, 0.0}, 0.0, fov, turn, p);
  CHECK(turn_pan == doctest::Approx(std::atan2(7.0, 5.0) - half).epsilon(1e-3));
  panned.yaw_rad = turn_pan;
  CHECK(WedgeCoversRoute(panned, turn, p));
}

TEST_CASE("The pan stops at the mast's range and is unwrapped for a route that passes behind") {
  RouteViewParams p;
  const double fov = 70.0 * kDeg;
  // a leg 80° to the right with a 45° mast: the pan stops at −45°
  p.max_pan_rad = 45.0 * kDeg;
  const Eigen::Vector2d d80(std::cos(-80.0 * kDeg), std::sin(-80.0 * kDeg));
  CHECK(AimAtRoute({0.0, 0.0}, 0.0, fov, {{0.0, 0.0}, 20.0 * d80}, p) ==
        doctest::Approx(-45.0 * kDeg));
  // a route that sweeps behind the rover from 135° to 225° (−135°), wider than the view: its
  // middle, straight back (±180°), not the 22.5° ahead the wrapped bearings' min and max give
  p.max_pan_rad = std::numbers::pi;
  p.ahead_m = 20.0;
  const Path2 behind{{0.0, 0.0}, {-5.0, 5.0}, {-5.0, -5.0}};
  CHECK(std::abs(AimAtRoute({0.0, 0.0}, 0.0, fov, behind, p)) ==
        doctest::Approx(std::numbers::pi).epsilon(1e-3));
  // off: the camera looks along the body
  p.aim_camera = false;
  CHECK(AimAtRoute({0.0, 0.0}, 0.0, fov, {{0.0, 0.0}, 20.0 * d80}, p) == 0.0);
  p.aim_camera = true;
  p.enabled = false;
  CHECK(AimAtRoute({0.0, 0.0}, 0.0, fov, {{0.0, 0.0}, 20.0 * d80}, p) == 0.0);
  // nothing beyond near_m (the goal under the mast): no pan
  CHECK(AimAtRoute({0.0, 0.0}, 0.0, fov, {{0.0, 0.0}, {0.0, 1.0}}, RouteViewParams{}) == 0.0);
}
