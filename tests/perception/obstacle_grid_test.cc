#include "perception/obstacle_grid.h"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "tests/perception/synthetic_scene.h"

namespace rover::perception {
namespace {

using testing::SyntheticTerrain;

// The surface raster of a height field sampled at every fine column centre of the grid.
std::vector<float> SurfaceOf(const SyntheticTerrain& terrain, const nav::GridMap& grid, int fine) {
  const int fx_size = grid.size_x() * fine, fy_size = grid.size_y() * fine;
  const double res = grid.resolution_m() / fine;
  std::vector<float> s(static_cast<std::size_t>(fx_size) * fy_size);
  for (int fy = 0; fy < fy_size; ++fy)
    for (int fx = 0; fx < fx_size; ++fx)
      s[fy * fx_size + fx] = static_cast<float>(terrain.Height(
          grid.origin_W().x() + (fx + 0.5) * res, grid.origin_W().y() + (fy + 0.5) * res));
  return s;
}

nav::GridMap Extracted(const SyntheticTerrain& terrain, const ObstacleMapParams& params,
                       const Eigen::Vector2d& p = {0.0, 0.0}) {
  nav::GridMap grid = MakeObstacleGrid(p, params);
  const auto surface = SurfaceOf(terrain, grid, params.fine_per_cell());
  ExtractObstacles(surface, surface, params.fine_per_cell(), params, &grid);
  return grid;
}

int Count(const nav::GridMap& grid, float value) {
  int n = 0;
  for (float v : grid.layer("occupancy")) n += v == value;
  return n;
}

TEST_CASE("The obstacle grid is rover-centred, 20 m at 0.5 m, aligned to the cell grid") {
  const ObstacleMapParams params;
  const nav::GridMap grid = MakeObstacleGrid({12.3, -4.1}, params);
  CHECK(grid.size_x() == 40);
  CHECK(grid.size_y() == 40);
  CHECK(grid.origin_W().x() == doctest::Approx(2.0));
  CHECK(grid.origin_W().y() == doctest::Approx(-14.5));
  CHECK(grid.Contains({12.3, -4.1}));
}

TEST_CASE("An inclined plane of 20 degrees has no obstacles: the ground is local, not global") {
  SyntheticTerrain slope;
  slope.gx = std::tan(20.0 * std::numbers::pi / 180.0);
  slope.gy = 0.1;
  const nav::GridMap grid = Extracted(slope, {});
  CHECK(Count(grid, nav::kLethalCost) == 0);
  CHECK(Count(grid, nav::kFreeCost) == grid.num_cells());
  // the local ground plane reproduces the terrain at the cell centre
  const auto c = grid.CenterOf({10, 30});
  CHECK(grid.at("ground_m", {10, 30}) == doctest::Approx(slope.Ground(c.x(), c.y())).epsilon(1e-4));
}

TEST_CASE("Rocks above the hazard height are occupied, lower ones are free, on a slope") {
  SyntheticTerrain terrain;
  terrain.gx = 0.15;
  terrain.rocks = {{{3.0, 2.0}, 0.4, 0.4}, {{-4.0, -3.0}, 0.6, 0.7}, {{6.0, -5.0}, 0.4, 0.15}};
  terrain.boxes = {{{-2.0, 5.0}, 0.2, 0.2, 0.3}};
  const ObstacleMapParams params;  // hazard 0.25 m, body clearance 0.6 m
  const nav::GridMap grid = Extracted(terrain, params);
  const auto occupied_at = [&](const Eigen::Vector2d& p) {
    return grid.at("occupancy", *grid.CellOf(p)) > nav::kFreeCost;
  };
  CHECK(occupied_at({3.0, 2.0}));
  CHECK(occupied_at({-4.0, -3.0}));
  CHECK(occupied_at({-2.0, 5.0}));
  CHECK_FALSE(occupied_at({6.0, -5.0}));
  CHECK(grid.at("rise_m", *grid.CellOf({-4.0, -3.0})) == doctest::Approx(0.7).epsilon(0.05));
  // nothing else: every occupied cell holds part of a tall rock or box
  const std::vector<std::pair<Eigen::Vector2d, double>> tall = {
      {{3.0, 2.0}, 0.4}, {{-4.0, -3.0}, 0.6}, {{-2.0, 5.0}, 0.3}};
  for (int i = 0; i < grid.num_cells(); ++i) {
    if (grid.layer("occupancy")[i] <= nav::kFreeCost) continue;
    bool near = false;
    for (const auto& [c, r] : tall)
      near = near || (grid.CenterOf(grid.CellOfIndex(i)) - c).norm() < r + 0.36;
    CHECK(near);
  }
}

TEST_CASE(
    "Rocks between the climbable step and the body clearance get step_occupancy, taller 100") {
  // boxes on cell boundaries (cells are 0.5 m, edges on multiples of 0.5 m): each covers exactly
  // 2 × 2 output cells
  SyntheticTerrain terrain;
  terrain.gx = 0.1;
  terrain.boxes = {{{3.0, 2.0}, 0.49, 0.49, 0.45},    // above the step, below the belly
                   {{-4.0, -3.0}, 0.49, 0.49, 0.59},  // just below the belly
                   {{-3.0, 5.0}, 0.49, 0.49, 0.61},   // just above the belly
                   {{6.0, -6.0}, 0.49, 0.49, 0.30}};  // below the step
  terrain.pits = {{{-6.0, 0.0}, 0.45, 0.4}};          // deeper than the hazard depth
  ObstacleMapParams params;
  params.hazard_height_m = 0.33;
  params.hazard_depth_m = 0.3;
  params.body_clearance_m = 0.6;
  params.step_occupancy = 75;
  const nav::GridMap grid = Extracted(terrain, params);
  const auto at = [&](double x, double y) { return grid.at("occupancy", *grid.CellOf({x, y})); };
  for (const double dx : {-0.25, 0.25})
    for (const double dy : {-0.25, 0.25}) {
      CHECK(at(3.0 + dx, 2.0 + dy) == 75.0f);
      CHECK(at(-4.0 + dx, -3.0 + dy) == 75.0f);
      CHECK(at(-3.0 + dx, 5.0 + dy) == nav::kLethalCost);
      CHECK(at(6.0 + dx, -6.0 + dy) == nav::kFreeCost);
    }
  CHECK(at(-6.0, 0.0) == nav::kLethalCost);
  // exactly the 2 × 2 cells of each box above the step, and the pit's cells, nothing else
  CHECK(Count(grid, 75.0f) == 8);
  // the pit's rim passes through the 4 cells meeting at its centre
  CHECK(Count(grid, nav::kLethalCost) == 4 + 4);
  CHECK(Count(grid, nav::kFreeCost) + Count(grid, 75.0f) + Count(grid, nav::kLethalCost) ==
        grid.num_cells());
  CHECK(grid.at("rise_m", *grid.CellOf({-3.25, 4.75})) == doctest::Approx(0.61).epsilon(1e-3));
  // the default step occupancy is 90
  params.step_occupancy = ObstacleMapParams{}.step_occupancy;
  CHECK(params.step_occupancy == 90);
  CHECK(Extracted(terrain, params).at("occupancy", *grid.CellOf({3.25, 2.25})) == 90.0f);
}

TEST_CASE("The obstacle grid does not depend on how many threads share its rows") {
  SyntheticTerrain terrain;
  terrain.gx = 0.15;
  terrain.gy = -0.05;
  terrain.rocks = {{{3.0, 2.0}, 0.4, 0.4}, {{-4.0, -3.0}, 0.6, 0.7}, {{6.0, -5.0}, 0.4, 0.15}};
  ObstacleMapParams params;
  params.threads = 1;
  const nav::GridMap one = Extracted(terrain, params);
  for (const int threads : {2, 3, 16}) {
    params.threads = threads;
    const nav::GridMap many = Extracted(terrain, params);
    CAPTURE(threads);
    for (const char* layer : {"occupancy", "ground_m", "rise_m", "sink_m"}) {
      const auto& a = one.layer(layer);
      const auto& b = many.layer(layer);
      REQUIRE(a.size() == b.size());
      int differ = 0;
      for (std::size_t i = 0; i < a.size(); ++i)
        differ += !(a[i] == b[i] || (std::isnan(a[i]) && std::isnan(b[i])));
      CHECK(differ == 0);
    }
  }
  CHECK(Count(one, nav::kFreeCost) < one.num_cells());  // there is something to get wrong
}

TEST_CASE("A tall rock's raised flanks are marked with it; a low rock alone stays free") {
  // a 0.4 m dome 1.2 m across: its top rises past the 0.25 m hazard height, its flanks do not
  SyntheticTerrain terrain;
  terrain.rocks = {{{3.1, 2.1}, 1.2, 0.4}, {{-5.0, -4.0}, 0.8, 0.2}};
  ObstacleMapParams params;
  params.flank_height_m = 0.0;
  const nav::GridMap tops = Extracted(terrain, params);
  params.flank_height_m = 0.15;
  const nav::GridMap flanks = Extracted(terrain, params);
  int tops_marked = 0, flanks_marked = 0, flank_cells = 0;
  for (int i = 0; i < tops.num_cells(); ++i) {
    const bool top = tops.layer("occupancy")[i] > nav::kFreeCost;
    const bool flank = flanks.layer("occupancy")[i] > nav::kFreeCost;
    tops_marked += top;
    flanks_marked += flank;
    CHECK((!top || flank));  // the tops stay marked
    if (flank && !top) {
      ++flank_cells;
      const double rise = flanks.layer("rise_m")[i];
      CHECK(rise > 0.15);
      CHECK(rise <= 0.25 + 1e-6);
      // on the tall rock, not the low one
      CHECK((flanks.CenterOf(flanks.CellOfIndex(i)) - Eigen::Vector2d(3.1, 2.1)).norm() <
            1.2 + 0.36);
    }
  }
  CHECK(tops_marked >= 1);
  CHECK(flank_cells >= 2);
  CHECK(flanks_marked == tops_marked + flank_cells);
  // the low rock (0.2 m) rises past the flank height, but nothing beside it is occupied
  CHECK(flanks.at("occupancy", *flanks.CellOf({-5.0, -4.0})) == nav::kFreeCost);
  CHECK(flanks.at("rise_m", *flanks.CellOf({-5.0, -4.0})) > 0.15);
}

TEST_CASE("A pit deeper than the hazard depth is occupied, a shallow one is free") {
  SyntheticTerrain terrain;
  terrain.pits = {{{4.0, 0.0}, 0.6, 0.5}, {{-4.0, 0.0}, 0.6, 0.1}};
  const nav::GridMap grid = Extracted(terrain, {});
  CHECK(grid.at("occupancy", *grid.CellOf({4.0, 0.0})) == nav::kLethalCost);
  CHECK(grid.at("sink_m", *grid.CellOf({4.0, 0.0})) == doctest::Approx(0.5).epsilon(1e-3));
  CHECK(grid.at("occupancy", *grid.CellOf({-4.0, 0.0})) == nav::kFreeCost);
}

TEST_CASE("Unobserved cells stay unknown; NaN columns are skipped") {
  SyntheticTerrain flat;
  const ObstacleMapParams params;
  nav::GridMap grid = MakeObstacleGrid({0.0, 0.0}, params);
  const int fine = params.fine_per_cell();
  std::vector<float> surface = SurfaceOf(flat, grid, fine);
  const int fx_size = grid.size_x() * fine;
  // the west half unobserved, one column NaN in an otherwise observed cell
  for (std::size_t i = 0; i < surface.size(); ++i)
    if (static_cast<int>(i % fx_size) < fx_size / 2)
      surface[i] = std::numeric_limits<float>::quiet_NaN();
  surface[30 * fine * fx_size + 30 * fine] = std::numeric_limits<float>::quiet_NaN();
  ExtractObstacles(surface, surface, fine, params, &grid);
  CHECK(Count(grid, nav::kUnknownCost) == grid.num_cells() / 2);
  CHECK(Count(grid, nav::kFreeCost) == grid.num_cells() / 2);
  CHECK(grid.at("occupancy", {30, 30}) == nav::kFreeCost);
  // nothing observed at all: all unknown
  nav::GridMap empty = MakeObstacleGrid({0.0, 0.0}, params);
  const std::vector<float> nothing(surface.size(), std::numeric_limits<float>::quiet_NaN());
  ExtractObstacles(nothing, nothing, fine, params, &empty);
  CHECK(Count(empty, nav::kUnknownCost) == empty.num_cells());
}

TEST_CASE("ObstacleMapParams rejects an octree resolution that does not divide the output") {
  ObstacleMapParams p;
  p.octree_resolution_m = 0.15;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("octree_resolution_m"),
                       std::invalid_argument);
  p = {};
  p.hazard_height_m = 0.0;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("hazard_height_m"), std::invalid_argument);
}

TEST_CASE("ObstacleMapParams demands a body clearance above the hazard height and a step level") {
  ObstacleMapParams p;
  CHECK(p.body_clearance_m == doctest::Approx(0.6));
  CHECK_NOTHROW(p.Validate());
  p.hazard_height_m = 0.6;  // equal: no room for a step level
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("body_clearance_m"), std::invalid_argument);
  p.body_clearance_m = 0.61;
  CHECK_NOTHROW(p.Validate());
  for (const int bad : {0, 100, -1}) {
    p = {};
    p.step_occupancy = bad;
    CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("step_occupancy"), std::invalid_argument);
  }
  p.step_occupancy = 1;
  CHECK_NOTHROW(p.Validate());
  p.step_occupancy = 99;
  CHECK_NOTHROW(p.Validate());
}

}  // namespace
}  // namespace rover::perception
