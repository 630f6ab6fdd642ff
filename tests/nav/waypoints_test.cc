#include "nav/waypoints.h"

#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>

#include "nav/traversal_cost.h"

using rover::nav::GridMap;

namespace {

// a fine elevation map over [0, sx·res) × [0, sy·res) from a height function
template <class F>
GridMap Elevation(double res, int sx, int sy, F height) {
  GridMap map({0, 0}, res, sx, sy);
  map.AddLayer("elevation_m", 0.0f);
  for (int iy = 0; iy < sy; ++iy)
    for (int ix = 0; ix < sx; ++ix) {
      const Eigen::Vector2d c = map.CenterOf({ix, iy});
      map.at("elevation_m", {ix, iy}) = static_cast<float>(height(c.x(), c.y()));
    }
  return map;
}

}  // namespace

TEST_CASE("Traversal cost of a plane follows its slope and a step is lethal") {
  const double slope = std::tan(10.0 * M_PI / 180.0);
  GridMap plane = Elevation(0.1, 50, 50, [&](double x, double) { return slope * x; });
  plane.at("elevation_m", {40, 40}) += 1.0f;  // a 1 m spike, far above max_step_m
  plane.at("elevation_m", {10, 40}) = rover::nav::kNoData;
  rover::nav::TraversalCostParams p;
  p.max_slope_deg = 20.0;
  p.max_step_m = 0.3;
  p.step_window_m = 0.2;
  rover::nav::AddTraversalCost(&plane, "elevation_m", "cost", p);
  const double expected = 99.0 * slope / std::tan(20.0 * M_PI / 180.0);
  CHECK(plane.at("cost", {20, 20}) == doctest::Approx(expected).epsilon(1e-4));
  CHECK(plane.at("cost", {40, 40}) == 100.0f);
  CHECK(plane.at("cost", {41, 41}) == 100.0f);  // within the step window of the spike
  CHECK(plane.at("cost", {10, 40}) == rover::nav::kUnknownCost);
  CHECK(plane.at("cost", {11, 40}) == doctest::Approx(expected).epsilon(1e-4));  // one-sided
}

TEST_CASE("The satellite map keeps hills and loses rocks smaller than about a metre") {
  // ground: a 4 m-high Gaussian hill (σ 5 m) and a 0.5 m-wide, 0.3 m-high rock on flat ground
  const auto height = [](double x, double y) {
    double h = 4.0 * std::exp(-((x - 15) * (x - 15) + (y - 15) * (y - 15)) / 50.0);
    if (std::hypot(x - 35.0, y - 15.0) < 0.25) h += 0.3;
    return h;
  };
  const GridMap fine = Elevation(0.1, 500, 300, height);
  const GridMap sat = rover::nav::MakeSatelliteMap(fine, "elevation_m", {});
  CHECK(sat.size_x() == 50);
  CHECK(sat.size_y() == 30);
  CHECK(*sat.Interpolate("elevation_m", {15.5, 15.5}) > 3.3);
  // the rock's 0.2 m² in a 1 m cell, then blurred: well under 3 cm left
  CHECK(*sat.Interpolate("elevation_m", {35.0, 15.0}) < 0.03);
  // a tilted plane stays a plane inside the blur margin
  const GridMap plane =
      Elevation(0.25, 120, 80, [](double x, double y) { return 0.1 * x - 0.05 * y; });
  const GridMap psat = rover::nav::MakeSatelliteMap(plane, "elevation_m", {});
  CHECK(psat.at("elevation_m", {15, 10}) ==
        doctest::Approx(0.1 * 15.5 - 0.05 * 10.5).epsilon(1e-4));
}

TEST_CASE("Waypoints along a route are evenly spaced 15-20 m apart and end at the goal") {
  struct Row {
    double length_m;
    int expected_count;
  };
  for (const Row& r : {Row{10, 1}, Row{20, 1}, Row{21, 2}, Row{57, 3}, Row{60, 3}, Row{100, 5},
                       Row{101, 6}, Row{163, 9}}) {
    INFO("route " << r.length_m << " m");
    const rover::nav::Path2 route{{0, 0}, {r.length_m / 2, 0}, {r.length_m / 2, r.length_m / 2}};
    const auto w = rover::nav::WaypointsAlong(route, 15, 20);
    REQUIRE(static_cast<int>(w.size()) == r.expected_count);
    CHECK((w.back() - route.back()).norm() < 1e-12);
    const double s = r.length_m / r.expected_count;
    CHECK(s <= 20 + 1e-9);
    if (r.length_m >= 60 || r.length_m <= 20) CHECK(s >= std::min(15.0, r.length_m) - 1e-9);
    // in order along the route
    double last = 0;
    for (const auto& p : w) {
      const double arc = rover::nav::ProjectOntoPath(route, p).arc_length_m;
      CHECK(arc > last);
      last = arc;
    }
  }
}

TEST_CASE("Automatic waypoints route around a hill too steep for the rover") {
  // a 12 m-high hill (σ 6 m: flanks ~45°... well over 20°) between start and goal
  const auto height = [](double x, double y) {
    return 12.0 * std::exp(-((x - 40) * (x - 40) + (y - 30) * (y - 30)) / 72.0);
  };
  const GridMap fine = Elevation(0.25, 320, 240, height);
  const auto plan = rover::nav::PlanWaypoints(fine, "elevation_m", {5, 30}, {75, 30}, {});
  REQUIRE(plan.status == rover::nav::PlanStatus::kFound);
  // no route cell on lethal slope, and the hill top is avoided by a wide margin
  for (const auto& p : plan.route_W) {
    CHECK(plan.satellite.at("cost", *plan.satellite.CellOf(p)) < 100.0f);
    CHECK((p - Eigen::Vector2d(40, 30)).norm() > 8.0);
  }
  CHECK(plan.route_length_m > 70.0);
  REQUIRE(plan.waypoints_W.size() >= 4u);
  CHECK(plan.waypoints_W.back() == Eigen::Vector2d(75, 30));
  for (std::size_t i = 1; i < plan.waypoints_W.size(); ++i) {
    const double gap = (plan.waypoints_W[i] - plan.waypoints_W[i - 1]).norm();
    CHECK(gap <= 20.0 + 1e-9);
  }
  // a goal off the map is a status, not a crash
  const auto off = rover::nav::PlanWaypoints(fine, "elevation_m", {-5, 30}, {75, 30}, {});
  CHECK(off.status == rover::nav::PlanStatus::kStartOffMap);
}

TEST_CASE("Manual waypoints keep the scene's order and end at the goal once") {
  using V = std::vector<Eigen::Vector2d>;
  CHECK(rover::nav::ManualWaypoints({}, {5, 5}) == V{{5, 5}});
  CHECK(rover::nav::ManualWaypoints({{1, 1}, {2, 2}}, {5, 5}) == V{{1, 1}, {2, 2}, {5, 5}});
  CHECK(rover::nav::ManualWaypoints({{1, 1}, {5, 5}}, {5, 5}) == V{{1, 1}, {5, 5}});
}

TEST_CASE("WaypointParams::Validate names nested fields") {
  rover::nav::WaypointParams p;
  p.search.cost_weight = -2;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("search.cost_weight"),
                       std::invalid_argument);
  p = {};
  p.max_spacing_m = 10;  // below min_spacing_m
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("max_spacing_m"), std::invalid_argument);
  p = {};
  p.satellite.resolution_m = 0;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("satellite.resolution_m"),
                       std::invalid_argument);
}
