#include "perception/traversability_cost.h"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "perception/elevation_map.h"
#include "tests/perception/synthetic_scene.h"

namespace rover::perception {
namespace {

using testing::SyntheticTerrain;

constexpr double kDeg = std::numbers::pi / 180.0;

// A 20 m elevation map of the terrain sampled at every cell centre, seen from 2 m above.
nav::GridMap MapOf(const SyntheticTerrain& terrain, double size_m = 8.0) {
  ElevationMapParams params;
  params.size_m = size_m;
  params.max_range_m = 100.0;
  ElevationMap map(params);
  std::vector<Eigen::Vector3f> points;
  const Eigen::Vector2d o = map.origin_W();
  for (int iy = 0; iy < map.cells(); ++iy)
    for (int ix = 0; ix < map.cells(); ++ix) {
      const double x = o.x() + (ix + 0.5) * 0.1, y = o.y() + (iy + 0.5) * 0.1;
      points.emplace_back(float(x), float(y), float(terrain.Height(x, y)));
    }
  map.UpdateWorld(points, {0.0, 0.0, terrain.Ground(0, 0) + 2.0});
  return map.ToGridMap();
}

TraversabilityCostParams Params() {
  TraversabilityCostParams p;
  p.limits.max_slope_deg = 25.0;
  p.limits.max_step_m = 0.3;
  p.limits.footprint_length_m = 3.0;
  p.limits.footprint_width_m = 3.0;
  p.max_roughness_m = 0.15;
  return p;
}

TEST_CASE(
    "A plane at 15 degrees has a slope of 15 +- 0.5 degrees everywhere in the elevation map") {
  for (const double azimuth_deg : {0.0, 37.0, 120.0}) {
    SyntheticTerrain plane;
    const double g = std::tan(15.0 * kDeg);
    plane.gx = g * std::cos(azimuth_deg * kDeg);
    plane.gy = g * std::sin(azimuth_deg * kDeg);
    const nav::GridMap cost = ComputeTraversabilityCost(MapOf(plane), Params());
    const auto& slope = cost.layer("slope_rad");
    int checked = 0;
    for (float s : slope) {
      if (std::isnan(s)) continue;
      CHECK(s / kDeg == doctest::Approx(15.0).epsilon(0.5 / 15.0));
      ++checked;
    }
    CHECK(checked > cost.num_cells() / 2);
    const float step = cost.at("step_m", {40, 40});
    CHECK(step < 0.01f);  // the slope's own rise is not a step
  }
}

TEST_CASE("Cost grows strictly with slope and is lethal beyond the rover's slope limit") {
  double previous = -1.0;
  for (const double deg : {0.0, 4.0, 8.0, 12.0, 16.0, 20.0, 24.0}) {
    SyntheticTerrain plane;
    plane.gx = std::tan(deg * kDeg);
    const float c = ComputeTraversabilityCost(MapOf(plane), Params()).at("cost", {40, 40});
    CHECK(c > previous);
    CHECK(c < nav::kLethalCost);
    previous = c;
  }
  SyntheticTerrain steep;
  steep.gx = std::tan(27.0 * kDeg);
  CHECK(ComputeTraversabilityCost(MapOf(steep), Params()).at("cost", {40, 40}) == nav::kLethalCost);
}

TEST_CASE("Cost grows strictly with step height and is lethal beyond the rover's step limit") {
  double previous = -1.0;
  for (const double h : {0.0, 0.05, 0.1, 0.15, 0.2, 0.25}) {
    SyntheticTerrain terrain;
    terrain.boxes.push_back({{1.1, 0.0}, 1.0, 1.0, h});  // edge at x = 0.1, between cells
    const nav::GridMap cost = ComputeTraversabilityCost(MapOf(terrain), Params());
    const float c = cost.at("cost", *cost.CellOf({0.0, 0.0}));
    // about the footprint plane, which the step itself tilts a little
    CHECK(cost.at("step_m", *cost.CellOf({0.0, 0.0})) == doctest::Approx(h).epsilon(0.06));
    CHECK(c > previous);
    CHECK(c < nav::kLethalCost);
    previous = c;
  }
  SyntheticTerrain wall;
  wall.boxes.push_back({{1.1, 0.0}, 1.0, 1.0, 0.4});
  const nav::GridMap cost = ComputeTraversabilityCost(MapOf(wall), Params());
  CHECK(cost.at("cost", *cost.CellOf({0.0, 0.0})) == nav::kLethalCost);
  CHECK(cost.at("cost", *cost.CellOf({-2.5, -2.5})) < 10.0f);
}

TEST_CASE("Unknown cells stay -1 and known cells get a cost in [0, 100]") {
  SyntheticTerrain plane;
  plane.gx = 0.1;
  nav::GridMap map = MapOf(plane);
  auto& h = map.layer("elevation_m");
  // blank the west half and one isolated cell
  for (int iy = 0; iy < map.size_y(); ++iy)
    for (int ix = 0; ix < map.size_x() / 2; ++ix) h[map.Index(ix, iy)] = nav::kNoData;
  h[map.Index(60, 60)] = nav::kNoData;
  const nav::GridMap cost = ComputeTraversabilityCost(map, Params());
  for (int i = 0; i < cost.num_cells(); ++i) {
    const float c = cost.layer("cost")[i];
    if (std::isnan(h[i])) {
      CHECK(c == nav::kUnknownCost);
    } else {
      CHECK((c == nav::kUnknownCost || (c >= 0.0f && c <= 100.0f)));
    }
  }
  CHECK(cost.at("cost", {60, 60}) == nav::kUnknownCost);
  CHECK(cost.at("cost", {70, 40}) >= 0.0f);
  // an empty map is all unknown
  nav::GridMap empty(Eigen::Vector2d::Zero(), 0.1, 10, 10);
  empty.AddLayer("elevation_m");
  // (the map held by name: a range-for over a layer of the temporary would read freed memory)
  const nav::GridMap empty_cost = ComputeTraversabilityCost(empty, Params());
  for (float c : empty_cost.layer("cost")) CHECK(c == nav::kUnknownCost);
}

TEST_CASE("TraversabilityCost is lethal exactly past each limit and at most 98 inside them") {
  const auto p = Params();
  CHECK(TraversabilityCost(0, 0, 0, p) == 0.0f);
  CHECK(TraversabilityCost(24.9 * kDeg, 0.299, 0.149, p) < 98.0f + 1e-4f);
  CHECK(TraversabilityCost(25.1 * kDeg, 0, 0, p) == nav::kLethalCost);
  CHECK(TraversabilityCost(0, 0.301, 0, p) == nav::kLethalCost);
  CHECK(TraversabilityCost(0, 0, 0.151, p) == nav::kLethalCost);
  // with a belly clearance, a step the rover may straddle gets the straddle level, taller 100;
  // slope and roughness stay lethal
  TraversabilityCostParams straddle = p;
  straddle.body_clearance_m = 0.6;
  CHECK(TraversabilityCost(0, 0.301, 0, straddle) == kStraddleCost);
  CHECK(TraversabilityCost(0, 0.6, 0, straddle) == kStraddleCost);
  CHECK(TraversabilityCost(0, 0.61, 0, straddle) == nav::kLethalCost);
  CHECK(TraversabilityCost(0, 0.4, 0.151, straddle) == nav::kLethalCost);
  CHECK(TraversabilityCost(25.1 * kDeg, 0.4, 0, straddle) == nav::kLethalCost);
  straddle.body_clearance_m = 0.2;  // below the step limit
  CHECK_THROWS_WITH_AS(straddle.Validate(), doctest::Contains("body_clearance_m"),
                       std::invalid_argument);
  TraversabilityCostParams bad = p;
  bad.slope_weight = bad.step_weight = bad.roughness_weight = 0.0;
  CHECK_THROWS_WITH_AS(bad.Validate(), doctest::Contains("weights"), std::invalid_argument);
  bad = p;
  bad.limits.max_slope_deg = 90.0;
  CHECK_THROWS_WITH_AS(bad.Validate(), doctest::Contains("limits.max_slope_deg"),
                       std::invalid_argument);
}

}  // namespace
}  // namespace rover::perception
