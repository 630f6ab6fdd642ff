#include "nav/straddle.h"

#include <doctest/doctest.h>

#include "nav/astar.h"

namespace rover::nav {
namespace {

StraddleParams Rover() {
  StraddleParams p;
  p.obstacle_cost = 90.0;
  p.track_m = 2.8;
  p.wheel_width_m = 0.4;
  p.length_m = 3.3;
  p.margin_m = 0.1;
  return p;
}

GridMap EmptyMap(double size_x_m, double size_y_m, double res) {
  GridMap map({0.0, 0.0}, res, static_cast<int>(size_x_m / res), static_cast<int>(size_y_m / res));
  map.AddLayer("cost", 0.0f);
  return map;
}

void Set(GridMap* map, const Eigen::Vector2d& p_W, float value) {
  map->layer("cost")[map->Index(*map->CellOf(p_W))] = value;
}

TEST_CASE("heading bins fold a direction and its reverse into 22.5 degree bins") {
  CHECK(StraddleHeadingBin(1, 0) == 0);
  CHECK(StraddleHeadingBin(-1, 0) == 0);
  CHECK(StraddleHeadingBin(0, 1) == 4);
  CHECK(StraddleHeadingBin(0, -1) == 4);
  CHECK(StraddleHeadingBin(1, 1) == 2);
  CHECK(StraddleHeadingBin(-1, -1) == 2);
  CHECK(StraddleHeadingBin(-1, 1) == 6);
  CHECK(StraddleHeadingBin(std::cos(0.3927), std::sin(0.3927)) == 1);
  CHECK(StraddleHeadingBin(1, -1e-9) == 0);  // just below 180°: wraps to bin 0
  CHECK(StraddleHeadingBin(0, 0) == 0);
}

TEST_CASE("a rock under the belly is clear, the same rock under a wheel track is not") {
  GridMap map = EmptyMap(20, 20, 0.1);
  const Eigen::Vector2d rock(10.05, 10.05);
  Set(&map, rock, 90.0f);
  const auto masks = StraddleMasks(map, "cost", 100.0, Rover());
  // centred on the rock, any heading: the rock passes between the tracks (|lateral| < 1.1 m)
  // when it is in line; across, it is 0 m ahead
  for (int k = 0; k < kStraddleHeadings; ++k)
    CHECK(TracksClear(map, masks, rock, std::cos(k * 0.3927), std::sin(k * 0.3927)));
  // 1.4 m to the side of the rock, heading along x: the rock is under the right track
  CHECK_FALSE(TracksClear(map, masks, rock + Eigen::Vector2d(0, 1.4), 1, 0));
  // turned 90°, the same offset puts it 1.4 m ahead on the centre line: clear
  CHECK(TracksClear(map, masks, rock + Eigen::Vector2d(0, 1.4), 0, 1));
  // beyond the track's outer edge (1.6 m + margin + half a cell) it is clear again
  CHECK(TracksClear(map, masks, rock + Eigen::Vector2d(0, 1.9), 1, 0));
  // ahead of the footprint along the heading: clear
  CHECK(TracksClear(map, masks, rock + Eigen::Vector2d(-1.9, 1.4), 1, 0));
  // lethal and free cells are no straddle obstacles
  GridMap other = EmptyMap(20, 20, 0.1);
  Set(&other, rock, 100.0f);
  Set(&other, rock + Eigen::Vector2d(2, 0), 89.0f);
  for (auto m : StraddleMasks(other, "cost", 100.0, Rover())) CHECK(m == 0);
}

TEST_CASE("A* drives along a row of straddle rocks where a disc inflation must detour") {
  GridMap map = EmptyMap(20, 10, 0.25);
  for (double x = 6.0; x <= 14.0; x += 0.25) Set(&map, {x + 0.1, 5.1}, 90.0f);
  AStarParams p;
  p.cost_model = CostModel::kBinary;
  p.inflation_radius_m = 1.6;
  p.lethal_cost = 100.0;
  p.straddle = Rover();
  const Eigen::Vector2d start(1.1, 5.1), goal(18.9, 5.1);
  AStarPlanner planner;
  const AStarResult straddled = planner.Plan(map, "cost", start, goal, p);
  REQUIRE(straddled.status == PlanStatus::kFound);
  CHECK(straddled.cost == doctest::Approx(17.75).epsilon(1e-9));  // straight: 71 cells × 0.25 m
  const auto masks = planner.straddle_masks();
  for (std::size_t i = 1; i < straddled.path_W.size(); ++i) {
    const Eigen::Vector2d d = straddled.path_W[i] - straddled.path_W[i - 1];
    CHECK(TracksClear(map, masks, straddled.path_W[i], d.x(), d.y()));
  }
  // every such rock lethal instead: the disc inflation closes the straight line
  AStarParams disc = p;
  disc.straddle = {};
  disc.lethal_cost = 90.0;
  const AStarResult detour = planner.Plan(map, "cost", start, goal, disc);
  REQUIRE(detour.status == PlanStatus::kFound);
  CHECK(detour.cost > straddled.cost + 1.0);
}

TEST_CASE("A* cannot straddle a wall of step rocks across its way") {
  GridMap map = EmptyMap(20, 10, 0.25);
  for (double y = 0.0; y < 10.0; y += 0.25) Set(&map, {10.1, y + 0.1}, 90.0f);
  AStarParams p;
  p.cost_model = CostModel::kBinary;
  p.inflation_radius_m = 1.6;
  p.straddle = Rover();
  const AStarResult r = PlanAStar(map, "cost", {2.1, 5.1}, {18.1, 5.1}, p);
  CHECK(r.status == PlanStatus::kNoPath);
  // without straddle checks the wall (below lethal) would be driven through
  p.straddle = {};
  CHECK(PlanAStar(map, "cost", {2.1, 5.1}, {18.1, 5.1}, p).status == PlanStatus::kFound);
}

TEST_CASE("straddle parameters are validated by name") {
  StraddleParams p = Rover();
  p.Validate();
  p.wheel_width_m = 3.0;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("wheel_width_m"), std::invalid_argument);
  p = Rover();
  p.obstacle_cost = 120.0;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("obstacle_cost"), std::invalid_argument);
  AStarParams a;
  a.straddle = Rover();
  a.lethal_cost = 80.0;
  CHECK_THROWS_WITH_AS(a.Validate(), doctest::Contains("straddle.obstacle_cost"),
                       std::invalid_argument);
}

}  // namespace
}  // namespace rover::nav
