#include "nav/route_view.h"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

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
}
