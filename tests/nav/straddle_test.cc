#include "nav/straddle.h"

#include <doctest/doctest.h>

#include <bit>
#include <cmath>
#include <numbers>
#include <random>

#include "nav/astar.h"
#include "nav/pose2.h"
#include "tests/nav/test_rover_tracks.h"

namespace rover::nav {
namespace {

StraddleParams Rover() { return testing::RoverTracks(); }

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
  // cheaper cells are no obstacles
  GridMap other = EmptyMap(20, 20, 0.1);
  Set(&other, rock + Eigen::Vector2d(2, 0), 89.0f);
  for (auto m : StraddleMasks(other, "cost", 100.0, Rover())) CHECK(m == 0);
}

TEST_CASE("a lethal cell beyond the disc inflation but under a corner wheel blocks that heading") {
  GridMap map = EmptyMap(20, 20, 0.1);
  const Eigen::Vector2d rock(10.05, 10.05);
  Set(&map, rock, 100.0f);
  const auto masks = StraddleMasks(map, "cost", 100.0, Rover());
  // the rover 1.25 m behind and 1.7 m beside it, heading along x: 2.1 m away, outside the
  // 1.6 m half-width, yet under the front right wheel
  const Eigen::Vector2d p = rock - Eigen::Vector2d(1.25, -1.7);
  CHECK((p - rock).norm() > 1.6);
  CHECK_FALSE(TracksClear(map, masks, p, 1, 0));
  CHECK(TracksClear(map, masks, p, 0, 1));  // turned 90°: 1.7 m ahead, 1.25 m aside, clear
  // a lethal block's interior adds nothing its edge does not: fill a 3 m square
  GridMap block = EmptyMap(20, 20, 0.1);
  for (double x = 8.05; x < 11.0; x += 0.1)
    for (double y = 8.05; y < 11.0; y += 0.1) Set(&block, {x, y}, 100.0f);
  const auto full = StraddleMasks(block, "cost", 100.0, Rover());
  GridMap ring = block;
  for (double x = 8.15; x < 10.9; x += 0.1)
    for (double y = 8.15; y < 10.9; y += 0.1) Set(&ring, {x, y}, 0.0f);
  const auto edge = StraddleMasks(ring, "cost", 100.0, Rover());
  int differing_outside = 0;
  for (int i = 0; i < block.num_cells(); ++i)
    if (full[i] != edge[i] && block.layer("cost")[i] < 100.0f) ++differing_outside;
  CHECK(differing_outside == 0);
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

TEST_CASE("the exact-pose track test agrees with the heading masks at every bin's heading") {
  GridMap map = EmptyMap(30, 30, 0.1);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 30.0);
  for (int i = 0; i < 60; ++i) Set(&map, {u(rng), u(rng)}, i % 3 == 0 ? 100.0f : 95.0f);
  // dimensions off the 0.05 m lattice, so that no cell lies exactly on a track's edge (where
  // the two tests' rounding may differ)
  StraddleParams rover = Rover();
  rover.track_m = 2.83;
  rover.wheel_width_m = 0.41;
  rover.length_m = 3.37;
  rover.margin_m = 0.07;
  const auto masks = StraddleMasks(map, "cost", 100.0, rover);
  std::uniform_real_distribution<double> inner(5.0, 25.0);
  int blocked = 0, compared = 0;
  for (int i = 0; i < 400; ++i) {
    const Eigen::Vector2d p(inner(rng), inner(rng));
    // the masks hold for a rover centred on the cell: compare there
    const Eigen::Vector2d c = map.CenterOf(*map.CellOf(p));
    for (int k = 0; k < kStraddleHeadings; ++k) {
      const double th = k * 3.14159265358979 / kStraddleHeadings;
      const bool at = TracksClearAt(map, "cost", rover, MakePose2(c.x(), c.y(), th));
      CHECK(at == TracksClear(map, masks, c, std::cos(th), std::sin(th)));
      blocked += at ? 0 : 1;
      ++compared;
    }
  }
  CHECK(blocked > compared / 20);  // the comparison saw blocked poses, not only clear ones
}

// the masks by their definition: every offset of the stencil written for every obstacle cell
// (straddle cells and the edges of lethal regions), the way StraddleMasks once computed them
std::vector<std::uint8_t> BruteForceMasks(const GridMap& map, double lethal_cost,
                                          const StraddleParams& p) {
  const int sx = map.size_x(), sy = map.size_y();
  const auto& cost = map.layer("cost");
  std::vector<std::uint8_t> masks(static_cast<std::size_t>(sx) * sy, 0);
  const auto lethal = [&](int x, int y) { return cost[y * sx + x] >= lethal_cost; };
  const double res = map.resolution_m();
  const double inner = 0.5 * (p.track_m - p.wheel_width_m) - p.margin_m;
  const double outer = 0.5 * (p.track_m + p.wheel_width_m) + p.margin_m;
  const double half_length = 0.5 * p.length_m;
  for (int qy = 0; qy < sy; ++qy)
    for (int qx = 0; qx < sx; ++qx) {
      const float v = cost[qy * sx + qx];
      if (v < p.obstacle_cost) continue;
      if (v >= lethal_cost && qx > 0 && qy > 0 && qx < sx - 1 && qy < sy - 1 &&
          lethal(qx - 1, qy) && lethal(qx + 1, qy) && lethal(qx, qy - 1) && lethal(qx, qy + 1))
        continue;  // inside a lethal region
      for (int k = 0; k < kStraddleHeadings; ++k) {
        const double th = k * std::numbers::pi / kStraddleHeadings;
        const double c = std::cos(th), s = std::sin(th);
        const double e = 0.5 * res * (std::abs(c) + std::abs(s));
        const int reach = static_cast<int>(std::ceil((std::hypot(half_length, outer) + e) / res));
        for (int oy = -reach; oy <= reach; ++oy)
          for (int ox = -reach; ox <= reach; ++ox) {
            const double along = (ox * c + oy * s) * res, lateral = (-ox * s + oy * c) * res;
            if (std::abs(along) > half_length + e) continue;
            const double l = std::abs(lateral);
            if (l + e < inner || l - e > outer) continue;
            const int x = qx - ox, y = qy - oy;
            if (x >= 0 && y >= 0 && x < sx && y < sy) masks[y * sx + x] |= 1u << k;
          }
      }
    }
  return masks;
}

TEST_CASE("the heading masks equal the stencil written cell by cell on random maps") {
  std::mt19937 rng(11);
  int blocked_bits = 0, compared = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const double res = trial % 3 == 0 ? 0.1 : trial % 3 == 1 ? 0.2 : 0.15;
    GridMap map = EmptyMap(trial % 2 ? 9.0 : 12.0, trial % 2 ? 11.0 : 7.0, res);
    auto& cost = map.layer("cost");
    std::uniform_int_distribution<int> cell(0, map.size_x() * map.size_y() - 1);
    // scattered step cells, a few lethal blocks (interior cells must not count), unknown cells
    for (int i = 0; i < 25; ++i) cost[cell(rng)] = 95.0f;
    for (int i = 0; i < 3; ++i) {
      const int c0 = cell(rng), x0 = c0 % map.size_x(), y0 = c0 / map.size_x();
      for (int y = y0; y < std::min(map.size_y(), y0 + 6); ++y)
        for (int x = x0; x < std::min(map.size_x(), x0 + 5); ++x)
          cost[y * map.size_x() + x] = 100.0f;
    }
    for (int i = 0; i < 20; ++i) cost[cell(rng)] = -1.0f;
    StraddleParams p = Rover();
    std::uniform_real_distribution<double> jitter(-0.15, 0.15);
    p.track_m += jitter(rng);
    p.length_m += 4 * jitter(rng);
    p.margin_m = std::max(0.0, p.margin_m + 0.5 * jitter(rng));
    const auto masks = StraddleMasks(map, "cost", 100.0, p);
    const auto brute = BruteForceMasks(map, 100.0, p);
    REQUIRE(masks.size() == brute.size());
    int mismatches = 0;
    for (std::size_t i = 0; i < masks.size(); ++i) {
      mismatches += masks[i] != brute[i];
      blocked_bits += std::popcount(brute[i]);
      compared += kStraddleHeadings;
    }
    CHECK(mismatches == 0);
  }
  CHECK(blocked_bits > compared / 10);  // the maps were far from empty
}

TEST_CASE("between two heading bins the exact-pose test sees a wheel the bins miss") {
  GridMap map = EmptyMap(20, 20, 0.1);
  const Eigen::Vector2d p(10.05, 10.05);
  // 2.22 m from the centre, at 52° behind-right when heading −50°: under the rear wheel
  Set(&map, p + Eigen::Vector2d(-2.2, 0.3), 95.0f);
  const double th = -50.0 * 3.14159265358979 / 180.0;
  CHECK_FALSE(TracksClearAt(map, "cost", Rover(), MakePose2(p.x(), p.y(), th)));
  CHECK(TracksClearAt(map, "cost", Rover(), MakePose2(p.x(), p.y(), 0.0)));
  StraddleParams off = Rover();
  off.obstacle_cost = 0.0;  // straddling off: nothing to test
  CHECK(TracksClearAt(map, "cost", off, MakePose2(p.x(), p.y(), th)));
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
