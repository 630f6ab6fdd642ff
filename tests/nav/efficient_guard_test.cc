#include "nav/efficient_guard.h"

#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>

#include "nav/nav_params.h"
#include "nav/pose2.h"

using rover::nav::CheckBlindPath;
using rover::nav::CheckStepDownPath;
using rover::nav::EfficientGuardParams;
using rover::nav::GridMap;
using rover::nav::MapServer;
using rover::nav::Mode;

namespace {

// a 40 m × 20 m global map of 0.1 m cells with one cell of `cost` at (x, y), written by `mode`
MapServer WithCell(double x, double y, float cost, Mode mode = Mode::kConservative) {
  MapServer server({0, 0}, 0.1, 400, 200);
  GridMap cell({x - 0.05, y - 0.05}, 0.1, 1, 1);
  cell.AddLayer("cost", cost);
  server.Merge(cell, "cost", mode, 0.0);
  return server;
}

EfficientGuardParams HalfWidth(double r) {
  EfficientGuardParams p;
  p.radius_m = r;
  return p;
}

}  // namespace

TEST_CASE("The step-down curve is blocked by a straddle rock under the footprint, not beside it") {
  // the rover at (4, 10) heading +x, the waypoint 20 m ahead: the curve is the straight line y = 10
  const auto X = rover::nav::MakePose2(4.0, 10.0, 0.0);
  const Eigen::Vector2d wp(24.0, 10.0);
  rover::nav::CurvePathParams curve;
  curve.min_turn_radius_m = 3.3;
  // a straddle-level rock 1.0 m beside the line at x = 14: under a 1.6 m half-width
  const auto near = WithCell(14.0, 11.0, 99.0f);
  const auto hit = CheckStepDownPath(near, X, wp, curve, HalfWidth(1.6));
  CHECK(hit.blocked);
  // first met where the 1.6 m disc reaches it: 10 m − sqrt(1.6² − 1.0²) along the line
  CHECK(hit.arc_m == doctest::Approx(10.0 - std::sqrt(1.6 * 1.6 - 1.0 * 1.0)).epsilon(0.03));
  CHECK(hit.max_cost == doctest::Approx(99.0));
  // the same rock 2 m beside the line is clear of the footprint
  CHECK_FALSE(CheckStepDownPath(WithCell(14.0, 12.0, 99.0f), X, wp, curve, HalfWidth(1.6)).blocked);
  // ordinary (slope) costs below the straddle level do not block the blind path
  CHECK_FALSE(CheckStepDownPath(WithCell(14.0, 10.0, 98.0f), X, wp, curve, HalfWidth(1.6)).blocked);
  // a rock 2 m behind the rover is off the curve's footprint; one 1 m behind is under it
  CHECK_FALSE(CheckStepDownPath(WithCell(2.0, 10.0, 100.0f), X, wp, curve, HalfWidth(1.6)).blocked);
  CHECK(CheckStepDownPath(WithCell(3.0, 10.0, 100.0f), X, wp, curve, HalfWidth(1.6)).blocked);
  // nor does a rock beyond ahead_m count
  auto shortp = HalfWidth(1.6);
  shortp.ahead_m = 5.0;
  CHECK_FALSE(CheckStepDownPath(near, X, wp, curve, shortp).blocked);
}

TEST_CASE("The blind path check follows the curve the efficient mode would drive") {
  // the waypoint is behind and to the left: the curve turns, so a rock on the straight line to
  // the waypoint is not on it, and one on the turn is
  const auto X = rover::nav::MakePose2(20.0, 10.0, 0.0);
  const Eigen::Vector2d wp(10.0, 16.0);
  rover::nav::CurvePathParams curve;
  curve.min_turn_radius_m = 3.0;
  const auto path = rover::nav::CurvePathToWaypoint(X, wp, curve).path_W;
  REQUIRE(path.size() > 10);
  const Eigen::Vector2d on_turn = path[path.size() / 4];
  CHECK(CheckBlindPath(WithCell(on_turn.x(), on_turn.y(), 100.0f), path, HalfWidth(0.5)).blocked);
  const Eigen::Vector2d on_chord = 0.5 * (X.translation() + wp);
  // the chord's midpoint lies well inside the turn, more than 0.5 m off the curve
  CHECK(rover::nav::ProjectOntoPath(path, on_chord).distance_m > 0.5);
  CHECK_FALSE(
      CheckBlindPath(WithCell(on_chord.x(), on_chord.y(), 100.0f), path, HalfWidth(0.5)).blocked);
}

TEST_CASE("EfficientGuardParams::Validate names the bad field") {
  EfficientGuardParams p;
  p.blocking_cost = 0.0;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("blocking_cost"), std::invalid_argument);
  p = {};
  p.radius_m = -1.0;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("radius_m"), std::invalid_argument);
  p = {};
  p.ahead_m = 0.5;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("ahead_m"), std::invalid_argument);
}

TEST_CASE("For the default rover the guard reaches the corner wheels: a rock beside the rear "
          "wheel blocks the step down, one beyond the footprint's circle does not") {
  // the default rover (3.3 m long, 3.2 m wide): the guard's radius is the circumscribed one,
  // hypot(1.6, 1.65) = 2.30 m, not the half-width
  rover::nav::NavParams p;
  rover::nav::ApplyRoverLimits(
      {.half_width_m = 1.6, .track_m = 2.8, .wheel_width_m = 0.4, .length_m = 3.3}, &p);
  const EfficientGuardParams& guard = p.manager.efficient_guard;
  CHECK(guard.radius_m == doctest::Approx(std::hypot(1.6, 1.65)));
  // the rover at (4, 10) heading +x to a waypoint 20 m ahead (mixed multi seed 8: mapped rock
  // 14251 under the rear-left wheel, 1.2 m behind and 1.5 m beside the centre, 1.9 m from it)
  const auto X = rover::nav::MakePose2(4.0, 10.0, 0.0);
  const Eigen::Vector2d wp(24.0, 10.0);
  rover::nav::CurvePathParams curve;
  curve.min_turn_radius_m = 3.3;
  const MapServer rear_wheel_rock = WithCell(2.8, 11.5, 100.0f);
  const auto at_wheel = CheckStepDownPath(rear_wheel_rock, X, wp, curve, guard);
  CHECK(at_wheel.blocked);
  CHECK(at_wheel.arc_m < 0.1);  // under the rover where it stands
  // the half-width alone (1.6 m) missed it
  CHECK_FALSE(CheckStepDownPath(rear_wheel_rock, X, wp, curve, HalfWidth(1.6)).blocked);
  // 2.5 m beside the straight path is outside the circle everywhere along it
  CHECK_FALSE(CheckStepDownPath(WithCell(10.0, 12.5, 100.0f), X, wp, curve, guard).blocked);
}
