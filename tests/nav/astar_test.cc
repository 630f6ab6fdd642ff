#include "nav/astar.h"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <queue>
#include <random>
#include <stdexcept>
#include <vector>

#include "nav/distance_transform.h"
#include "nav/pose2.h"
#include "nav/straddle.h"
#include "tests/nav/test_rover_tracks.h"

namespace {

using rover::nav::AStarParams;
using rover::nav::AStarPlanner;
using rover::nav::CostModel;
using rover::nav::GridMap;
using rover::nav::PlanAStar;
using rover::nav::PlanStatus;
using rover::nav::UnknownPolicy;

constexpr double kInf = std::numeric_limits<double>::infinity();

// an independent reference: Dijkstra from the start over the same step costs, written from the
// header's definition (not from the A* code): returns the cost to every cell. With straddle
// masks, a step needs the tracks along it clear at both ends, the start exempt.
std::vector<double> Dijkstra(const GridMap& map, const std::vector<float>& factors,
                             const Eigen::Vector2i& start,
                             const std::vector<std::uint8_t>& masks = {}) {
  const int sx = map.size_x(), sy = map.size_y();
  std::vector<double> dist(map.num_cells(), kInf);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  const int s = map.Index(start);
  if (factors[s] < 0) return dist;
  dist[s] = 0;
  open.push({0.0, s});
  while (!open.empty()) {
    const auto [d, i] = open.top();
    open.pop();
    if (d > dist[i]) continue;
    const int ix = i % sx, iy = i / sx;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const int nx = ix + dx, ny = iy + dy;
        if (nx < 0 || ny < 0 || nx >= sx || ny >= sy) continue;
        const int j = ny * sx + nx;
        if (factors[j] < 0) continue;
        if (dx != 0 && dy != 0 && (factors[iy * sx + nx] < 0 || factors[ny * sx + ix] < 0))
          continue;
        if (!masks.empty()) {
          const unsigned bit = 1u << rover::nav::StraddleHeadingBin(dx, dy);
          if ((masks[j] & bit) || (i != s && (masks[i] & bit))) continue;
        }
        const double len = map.resolution_m() * ((dx != 0 && dy != 0) ? std::sqrt(2.0) : 1.0);
        const double nd = d + len * factors[j];
        if (nd < dist[j]) {
          dist[j] = nd;
          open.push({nd, j});
        }
      }
  }
  return dist;
}

// a random cost grid: free, graded costs, lethal blobs and unknown cells
GridMap RandomGrid(std::mt19937_64& rng, int sx, int sy, double res) {
  GridMap map({-3.0, 2.0}, res, sx, sy);
  map.AddLayer("cost", 0.0f);
  auto& cost = map.layer("cost");
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double p_lethal = 0.05 + 0.25 * u(rng);
  for (auto& c : cost) {
    const double r = u(rng);
    if (r < p_lethal) {
      c = 100.0f;
    } else if (r < p_lethal + 0.05) {
      c = rover::nav::kUnknownCost;
    } else {
      c = static_cast<float>(std::floor(99.0 * u(rng) * u(rng)));
    }
  }
  return map;
}

}  // namespace

TEST_CASE("A* cost equals Dijkstra's on hundreds of random grids, for every cost model") {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> size(3, 40);
  int found = 0, not_found = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int sx = size(rng), sy = size(rng);
    const GridMap map = RandomGrid(rng, sx, sy, trial % 2 ? 0.5 : 0.1);
    AStarParams p;
    p.cost_model = trial % 3 == 0 ? CostModel::kBinary : CostModel::kCostWeighted;
    p.cost_weight = (trial % 5) * 1.5;
    p.lethal_cost = trial % 4 == 0 ? 60.0 : 100.0;
    p.unknown_policy = static_cast<UnknownPolicy>(trial % 3);
    p.inflation_radius_m = trial % 7 == 0 ? map.resolution_m() * 1.2 : 0.0;
    p.escape_inflation_at_start = false;
    p.goal_tolerance_m = trial % 6 == 0 ? map.resolution_m() * 2.5 : 0.0;
    std::uniform_int_distribution<int> ux(0, sx - 1), uy(0, sy - 1);
    const Eigen::Vector2i s(ux(rng), uy(rng)), g(ux(rng), uy(rng));
    const auto r = AStarPlanner().Plan(map, "cost", map.CenterOf(s), map.CenterOf(g), p);
    const auto factors = rover::nav::StepFactors(map, "cost", p);
    const auto dist = Dijkstra(map, factors, s);
    // the best goal cell under the tolerance
    double best = kInf;
    bool any_goal_free = false;
    for (int iy = 0; iy < sy; ++iy)
      for (int ix = 0; ix < sx; ++ix) {
        const bool in_goal =
            (ix == g.x() && iy == g.y()) ||
            (map.CenterOf({ix, iy}) - map.CenterOf(g)).norm() <= p.goal_tolerance_m;
        if (!in_goal || factors[map.Index(ix, iy)] < 0) continue;
        any_goal_free = true;
        best = std::min(best, dist[map.Index(ix, iy)]);
      }
    INFO("trial " << trial << " size " << sx << "x" << sy);
    if (factors[map.Index(s)] < 0) {
      CHECK(r.status == PlanStatus::kStartBlocked);
    } else if (!any_goal_free) {
      CHECK(r.status == PlanStatus::kGoalBlocked);
    } else if (best == kInf) {
      CHECK(r.status == PlanStatus::kNoPath);
      ++not_found;
    } else {
      REQUIRE(r.status == PlanStatus::kFound);
      ++found;
      CHECK(r.cost == doctest::Approx(best).epsilon(1e-9));
      // the reported cost is the cost of the reported cells, and no cell is blocked
      CHECK(rover::nav::PathCost(r.cells, factors, sx, map.resolution_m()) ==
            doctest::Approx(r.cost).epsilon(1e-12));
      for (const auto& c : r.cells) CHECK(map.at("cost", c) < p.lethal_cost);
    }
  }
  // the generator produces both outcomes, so both branches above were exercised
  CHECK(found > 150);
  CHECK(not_found > 5);
}

TEST_CASE(
    "A* cost equals Dijkstra's with inflation bands, straddling, start escape and projection") {
  // the features the plain property test leaves off, each on in part of the trials, against the
  // reference on the planner's own factors and masks (the start escape reopens cells)
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int> size(4, 40);
  int found = 0, not_found = 0, straddled = 0, banded = 0, escaped = 0, projected = 0;
  AStarPlanner planner;  // reused across trials, as the modes reuse it
  for (int trial = 0; trial < 400; ++trial) {
    const int sx = size(rng), sy = size(rng);
    const double res = trial % 2 ? 0.5 : 0.1;
    GridMap map = RandomGrid(rng, sx, sy, res);
    // every sixth grid is dear except next to obstacles: the start escape then reopens the
    // cheapest cells of the grid, which the heuristic must allow for
    const bool cheap_near_rocks = trial % 6 == 5;
    if (cheap_near_rocks) {
      const GridMap orig = map;
      for (int iy = 0; iy < sy; ++iy)
        for (int ix = 0; ix < sx; ++ix) {
          float& c = map.at("cost", {ix, iy});
          if (c >= 100.0f || c < 0.0f) continue;
          bool near = false;
          for (int dy = -2; dy <= 2; ++dy)
            for (int dx = -2; dx <= 2; ++dx) {
              const Eigen::Vector2i q(ix + dx, iy + dy);
              near = near || (orig.InBounds(q) && orig.at("cost", q) >= 100.0f);
            }
          c = near ? 0.0f : 90.0f;
        }
    }
    AStarParams p;
    p.cost_model = trial % 3 == 0 ? CostModel::kBinary : CostModel::kCostWeighted;
    p.cost_weight = (trial % 5) * 1.5;
    p.unknown_policy = static_cast<UnknownPolicy>(trial % 3);
    p.inflation_radius_m = trial % 4 != 0 ? res * (0.6 + 0.2 * (trial % 5)) : 0.0;
    if (trial % 4 == 1 || trial % 4 == 2) {
      p.inflation_band_m = res * (1 + trial % 4);
      p.inflation_band_weight = 0.5 + (trial % 7);
    }
    p.escape_inflation_at_start = trial % 3 != 2;
    if (trial % 10 == 9) {
      // factors up to 101 × 101: steps far beyond the open list's buckets (its overflow)
      p.cost_model = CostModel::kCostWeighted;
      p.cost_weight = 100.0;
      p.inflation_radius_m = res * 0.8;
      p.inflation_band_m = res * 4.0;
      p.inflation_band_weight = 100.0;
    }
    if (trial % 5 >= 2) {
      p.straddle.obstacle_cost = trial % 2 ? 85.0 : 93.0;
      p.straddle.track_m = res * (3 + trial % 3);
      p.straddle.wheel_width_m = res * 0.8;
      p.straddle.length_m = res * (2 + trial % 4);
      p.straddle.margin_m = 0.0;
      p.check_turn_sweep = false;  // path-dependent: the cell-state reference cannot model it
    }
    p.Validate();
    std::uniform_int_distribution<int> ux(0, sx - 1), uy(0, sy - 1);
    Eigen::Vector2i s(ux(rng), uy(rng));
    const Eigen::Vector2i g(ux(rng), uy(rng));
    // on those grids, start beside an obstacle (in its inflation), where the escape applies
    for (int k = 0; k < 50 && cheap_near_rocks; ++k) {
      const Eigen::Vector2i q(ux(rng), uy(rng));
      if (map.at("cost", q) == 0.0f) {
        s = q;
        break;
      }
    }
    // every fourth goal lies off the map, beyond its east or north side
    const bool off_map = trial % 4 == 3;
    const Eigen::Vector2d goal_W =
        off_map ? Eigen::Vector2d(map.CenterOf(g) + (trial % 8 == 3 ? Eigen::Vector2d(sx * res, 0)
                                                                    : Eigen::Vector2d(0, sy * res)))
                : map.CenterOf(g);
    const Eigen::Vector2d start_W = map.CenterOf(s) + Eigen::Vector2d(0.1, -0.2) * res;
    const auto r = planner.Plan(map, "cost", start_W, goal_W, p);
    if (r.status == PlanStatus::kStartBlocked) continue;
    REQUIRE(r.status != PlanStatus::kStartOffMap);
    const std::vector<float> factors = planner.factors();
    const std::vector<std::uint8_t> masks = planner.straddle_masks();
    const std::vector<float> plain = rover::nav::StepFactors(map, "cost", p);
    if (!p.escape_inflation_at_start) CHECK(factors == plain);
    if (factors != plain) ++escaped;
    CHECK(masks.empty() == !p.straddle.enabled());
    const auto dist = Dijkstra(map, factors, s, masks);
    // the goal set: the goal cell, or every passable border cell priced at the largest factor
    float max_factor = 1.0f;
    for (float f : factors) max_factor = std::max(max_factor, f);
    double best = kInf;
    bool any_goal_free = false;
    for (int iy = 0; iy < sy; ++iy)
      for (int ix = 0; ix < sx; ++ix) {
        const int i = map.Index(ix, iy);
        const bool border = ix == 0 || iy == 0 || ix == sx - 1 || iy == sy - 1;
        if (factors[i] < 0 || (off_map ? !border : Eigen::Vector2i(ix, iy) != g)) continue;
        any_goal_free = true;
        const double rest = off_map ? max_factor * (map.CenterOf({ix, iy}) - goal_W).norm() : 0;
        best = std::min(best, dist[i] + rest);
      }
    INFO("trial " << trial << " size " << sx << "x" << sy);
    if (!any_goal_free) {
      CHECK(r.status == PlanStatus::kGoalBlocked);
    } else if (best == kInf) {
      CHECK(r.status == PlanStatus::kNoPath);
      ++not_found;
    } else {
      REQUIRE(r.status == PlanStatus::kFound);
      ++found;
      CHECK(r.goal_projected == off_map);
      const int gi = map.Index(r.goal_cell);
      const double rest = off_map ? max_factor * (map.CenterOf(r.goal_cell) - goal_W).norm() : 0.0;
      // the border's remainder is held in single precision
      CHECK(r.cost + rest == doctest::Approx(best).epsilon(off_map ? 1e-6 : 1e-9));
      CHECK(r.cost == doctest::Approx(dist[gi]).epsilon(1e-9));
      CHECK(rover::nav::PathCost(r.cells, factors, sx, res) ==
            doctest::Approx(r.cost).epsilon(1e-12));
      // every step keeps the tracks clear (the start exempt)
      for (std::size_t k = 1; k < r.cells.size() && !masks.empty(); ++k) {
        const Eigen::Vector2i d = r.cells[k] - r.cells[k - 1];
        const unsigned bit = 1u << rover::nav::StraddleHeadingBin(d.x(), d.y());
        CHECK((masks[map.Index(r.cells[k])] & bit) == 0);
        if (k > 1) CHECK((masks[map.Index(r.cells[k - 1])] & bit) == 0);
      }
      if (p.straddle.enabled()) ++straddled;
      if (p.inflation_band_m > 0) ++banded;
      if (off_map) ++projected;
    }
  }
  MESSAGE("found " << found << ", no path " << not_found << "; of the found: straddling "
                   << straddled << ", banded " << banded << ", projected " << projected
                   << "; start escapes " << escaped);
  CHECK(found > 100);
  CHECK(not_found > 5);
  CHECK(straddled > 15);
  CHECK(banded > 20);
  CHECK(escaped > 5);
  CHECK(projected > 20);
}

TEST_CASE("A* finds the straight octile path on an empty grid") {
  GridMap map({0, 0}, 0.5, 200, 200);
  map.AddLayer("cost", 0.0f);
  AStarParams p;
  p.cost_model = CostModel::kBinary;
  const auto r = rover::nav::PlanAStar(map, "cost", {0.25, 0.25}, {99.75, 99.75}, p);
  REQUIRE(r.status == PlanStatus::kFound);
  CHECK(r.cost == doctest::Approx(199 * 0.5 * std::sqrt(2.0)).epsilon(1e-12));
  CHECK(r.cells.size() == 200u);
  // a perfect heuristic expands only the diagonal
  CHECK(r.expansions <= 400);
}

TEST_CASE("A* goes around a wall and keeps the inflation radius from it") {
  GridMap map({0, 0}, 0.1, 100, 100);
  map.AddLayer("cost", 0.0f);
  for (int iy = 0; iy < 80; ++iy) map.at("cost", {50, iy}) = 100.0f;  // wall x=5.0..5.1, y<8
  AStarParams p;
  p.cost_model = CostModel::kBinary;
  p.inflation_radius_m = 0.55;
  const auto r = rover::nav::PlanAStar(map, "cost", {2.0, 2.0}, {8.0, 2.0}, p);
  REQUIRE(r.status == PlanStatus::kFound);
  double min_clearance = kInf;
  for (const auto& c : r.cells)
    for (int iy = 0; iy < 80; ++iy)
      min_clearance = std::min(min_clearance, (map.CenterOf(c) - map.CenterOf({50, iy})).norm());
  CHECK(min_clearance > 0.55);
  // the path climbs over the wall's end at y >= 8 + radius
  double max_y = 0;
  for (const auto& q : r.path_W) max_y = std::max(max_y, q.y());
  CHECK(max_y > 8.5);
  CHECK(r.path_W.front() == Eigen::Vector2d(2.0, 2.0));
  CHECK(r.path_W.back() == Eigen::Vector2d(8.0, 2.0));
}

TEST_CASE("A* cost-weighted detours around a costly band that binary A* crosses") {
  GridMap map({0, 0}, 0.5, 40, 40);
  map.AddLayer("cost", 0.0f);
  for (int iy = 0; iy < 34; ++iy)
    for (int ix = 18; ix < 22; ++ix) map.at("cost", {ix, iy}) = 80.0f;
  AStarParams binary;
  binary.cost_model = CostModel::kBinary;
  AStarParams weighted;
  weighted.cost_weight = 20.0;  // 2 m of band at factor 17 costs more than the 29 m detour
  const auto rb = rover::nav::PlanAStar(map, "cost", {2, 5}, {18, 5}, binary);
  const auto rw = rover::nav::PlanAStar(map, "cost", {2, 5}, {18, 5}, weighted);
  REQUIRE(rb.status == PlanStatus::kFound);
  REQUIRE(rw.status == PlanStatus::kFound);
  float max_cost_w = 0;
  for (const auto& c : rw.cells) max_cost_w = std::max(max_cost_w, map.at("cost", c));
  CHECK(max_cost_w == 0.0f);  // the detour over y >= 17 m avoids the band entirely
  float max_cost_b = 0;
  for (const auto& c : rb.cells) max_cost_b = std::max(max_cost_b, map.at("cost", c));
  CHECK(max_cost_b == 80.0f);
}

TEST_CASE("A* reports start and goal blocked, no path, and a start off the map") {
  GridMap map({0, 0}, 1.0, 10, 10);
  map.AddLayer("cost", 0.0f);
  map.at("cost", {1, 1}) = 100.0f;
  map.at("cost", {8, 8}) = 100.0f;
  for (int iy = 0; iy < 10; ++iy) map.at("cost", {5, iy}) = 100.0f;
  AStarParams p;
  CHECK(rover::nav::PlanAStar(map, "cost", {1.5, 1.5}, {3.5, 3.5}, p).status ==
        PlanStatus::kStartBlocked);
  CHECK(rover::nav::PlanAStar(map, "cost", {7.5, 7.5}, {8.5, 8.5}, p).status ==
        PlanStatus::kGoalBlocked);
  CHECK(rover::nav::PlanAStar(map, "cost", {2.5, 2.5}, {8.5, 2.5}, p).status ==
        PlanStatus::kNoPath);
  CHECK(rover::nav::PlanAStar(map, "cost", {-1.0, 2.5}, {3.5, 2.5}, p).status ==
        PlanStatus::kStartOffMap);
  // a tolerance around a blocked goal cell reaches a free neighbour
  p.goal_tolerance_m = 1.0;
  const auto r = rover::nav::PlanAStar(map, "cost", {7.5, 7.5}, {8.5, 8.5}, p);
  REQUIRE(r.status == PlanStatus::kFound);
  CHECK((map.CenterOf(r.goal_cell) - Eigen::Vector2d(8.5, 8.5)).norm() <= 1.0);
}

TEST_CASE("A* treats unknown cells by the configured policy") {
  GridMap map({0, 0}, 1.0, 9, 3);
  map.AddLayer("cost", 0.0f);
  for (int iy = 0; iy < 3; ++iy) map.at("cost", {4, iy}) = rover::nav::kUnknownCost;
  AStarParams p;
  p.unknown_policy = UnknownPolicy::kLethal;
  CHECK(rover::nav::PlanAStar(map, "cost", {0.5, 1.5}, {8.5, 1.5}, p).status ==
        PlanStatus::kNoPath);
  p.unknown_policy = UnknownPolicy::kFree;
  const auto free_run = rover::nav::PlanAStar(map, "cost", {0.5, 1.5}, {8.5, 1.5}, p);
  REQUIRE(free_run.status == PlanStatus::kFound);
  CHECK(free_run.cost == doctest::Approx(8.0));
  p.unknown_policy = UnknownPolicy::kCost;
  p.unknown_cost = 50.0;
  p.cost_weight = 2.0;
  const auto cost_run = rover::nav::PlanAStar(map, "cost", {0.5, 1.5}, {8.5, 1.5}, p);
  REQUIRE(cost_run.status == PlanStatus::kFound);
  CHECK(cost_run.cost == doctest::Approx(7.0 + 1.0 * (1 + 2.0 * 0.5)));
}

TEST_CASE("A* projects a goal off the map to the best reachable border cell") {
  GridMap map({0, 0}, 1.0, 20, 20);
  map.AddLayer("cost", 0.0f);
  // the east border is walled except a gap at y = 15..16
  for (int iy = 0; iy < 20; ++iy)
    if (iy != 15) map.at("cost", {19, iy}) = 100.0f;
  AStarParams p;
  p.cost_model = CostModel::kBinary;
  const auto r = rover::nav::PlanAStar(map, "cost", {2.5, 10.5}, {40.0, 10.5}, p);
  REQUIRE(r.status == PlanStatus::kFound);
  CHECK(r.goal_projected);
  // among border cells, the open one on the east side is cheapest (start→cell + cell→goal)
  CHECK(r.goal_cell == Eigen::Vector2i(19, 15));
  // with the whole border open the path heads straight east
  GridMap open({0, 0}, 1.0, 20, 20);
  open.AddLayer("cost", 0.0f);
  const auto s = rover::nav::PlanAStar(open, "cost", {2.5, 10.5}, {40.0, 10.5}, p);
  REQUIRE(s.status == PlanStatus::kFound);
  CHECK(s.goal_cell == Eigen::Vector2i(19, 10));
  CHECK(s.cost == doctest::Approx(17.0));
  // on a costly grid the path still heads for the border facing the goal, not the nearest one
  GridMap costly({0, 0}, 1.0, 40, 20);
  costly.AddLayer("cost", 30.0f);
  AStarParams w;
  w.cost_weight = 3.0;
  const auto c = rover::nav::PlanAStar(costly, "cost", {3.5, 10.5}, {200.0, 10.5}, w);
  REQUIRE(c.status == PlanStatus::kFound);
  CHECK(c.goal_cell.x() == 39);
  // a border entirely lethal is a status, not a crash
  GridMap closed({0, 0}, 1.0, 5, 5);
  closed.AddLayer("cost", 100.0f);
  closed.at("cost", {2, 2}) = 0.0f;
  CHECK(rover::nav::PlanAStar(closed, "cost", {2.5, 2.5}, {50, 50}, p).status ==
        PlanStatus::kGoalBlocked);
}

TEST_CASE("A* lets a start inside the inflated band back away without cutting clearance") {
  GridMap map({0, 0}, 0.1, 60, 60);
  map.AddLayer("cost", 0.0f);
  map.at("cost", {30, 30}) = 100.0f;
  AStarParams p;
  p.cost_model = CostModel::kBinary;
  p.inflation_radius_m = 0.5;
  const Eigen::Vector2d start(3.25, 3.05);  // 0.2 m from the rock
  const auto r = rover::nav::PlanAStar(map, "cost", start, {5.5, 3.05}, p);
  REQUIRE(r.status == PlanStatus::kFound);
  const Eigen::Vector2d rock = map.CenterOf({30, 30});
  const double d0 = (map.CenterOf(r.cells.front()) - rock).norm();
  for (const auto& c : r.cells) CHECK((map.CenterOf(c) - rock).norm() >= d0 - 1e-9);
  p.escape_inflation_at_start = false;
  CHECK(rover::nav::PlanAStar(map, "cost", start, {5.5, 3.05}, p).status ==
        PlanStatus::kStartBlocked);
}

TEST_CASE("A* stays optimal when the start escape reopens the cheapest cells of the grid") {
  // rocks (#) whose inflation covers nearly everything; only the dear cells (o) lie outside it,
  // so the reopened cells near the start are cheaper than any other passable cell and the
  // heuristic's smallest factor must count them (a found regression: cost 7.83 instead of 7)
  const char* rows[] = {
      "ooo.....#.",  // y = 8
      "o.........",  //
      "..........",  //
      "..........",  //
      "..........",  // y = 4: the start at x = 4
      "..........",  //
      "...#.#....",  //
      "..........",  //
      "....#.#...",  // y = 0
  };
  GridMap map({0, 0}, 1.0, 10, 9);
  map.AddLayer("cost", 0.0f);
  for (int iy = 0; iy < 9; ++iy)
    for (int ix = 0; ix < 10; ++ix) {
      const char c = rows[8 - iy][ix];
      map.at("cost", {ix, iy}) = c == '#' ? 100.0f : c == 'o' ? 90.0f : 0.0f;
    }
  AStarParams p;
  p.cost_weight = 2.25;
  p.inflation_radius_m = 5.45;
  AStarPlanner planner;
  const auto r = planner.Plan(map, "cost", map.CenterOf({4, 4}), map.CenterOf({9, 6}), p);
  REQUIRE(r.status == PlanStatus::kFound);
  const auto dist = Dijkstra(map, planner.factors(), {4, 4});
  CHECK(planner.factors() != rover::nav::StepFactors(map, "cost", p));  // the escape reopened
  CHECK(r.cost == doctest::Approx(dist[map.Index(9, 6)]).epsilon(1e-12));
}

TEST_CASE("A* pays for one dear cell when the detour costs more, however dear the cell") {
  // a wall with one gap cell of factor 51 (cost 50, weight 100): that step lies far above the
  // open list's buckets, yet the gap (≈ 60) beats the detour round the wall's end (≈ 72)
  GridMap map({0, 0}, 1.0, 60, 50);
  map.AddLayer("cost", 0.0f);
  for (int iy = 0; iy <= 40; ++iy) map.at("cost", {30, iy}) = 100.0f;
  map.at("cost", {30, 5}) = 50.0f;
  AStarParams p;
  p.cost_weight = 100.0;
  AStarPlanner planner;
  const auto r = planner.Plan(map, "cost", map.CenterOf({25, 5}), map.CenterOf({35, 5}), p);
  REQUIRE(r.status == PlanStatus::kFound);
  const auto dist = Dijkstra(map, planner.factors(), {25, 5});
  CHECK(r.cost == doctest::Approx(dist[map.Index(35, 5)]).epsilon(1e-12));
  CHECK(r.cost == doctest::Approx(4.0 + 51.0 + 5.0).epsilon(1e-12));  // straight through
}

TEST_CASE("With a goal region, A* minimises cost plus the region's terminal cost (Dijkstra)") {
  std::mt19937_64 rng(23);
  std::uniform_int_distribution<int> size(4, 40);
  int found = 0, short_of_goal = 0, blocked_goal_reached = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int sx = size(rng), sy = size(rng);
    const GridMap map = RandomGrid(rng, sx, sy, trial % 2 ? 0.5 : 0.1);
    AStarParams p;
    p.cost_model = trial % 3 == 0 ? CostModel::kBinary : CostModel::kCostWeighted;
    p.cost_weight = 2.0;
    p.inflation_radius_m = trial % 4 == 0 ? map.resolution_m() * 1.2 : 0.0;
    p.escape_inflation_at_start = false;
    p.goal_tolerance_m = trial % 5 == 0 ? map.resolution_m() * 1.5 : 0.0;
    p.goal_region_m = map.resolution_m() * (2.0 + trial % 4);
    std::uniform_int_distribution<int> ux(0, sx - 1), uy(0, sy - 1);
    const Eigen::Vector2i s(ux(rng), uy(rng)), g(ux(rng), uy(rng));
    const auto r = AStarPlanner().Plan(map, "cost", map.CenterOf(s), map.CenterOf(g), p);
    const auto factors = rover::nav::StepFactors(map, "cost", p);
    float max_factor = 1.0f;
    for (float f : factors) max_factor = std::max(max_factor, f);
    // the header's definition, written out: the terminal cost of each cell of the goal set
    const auto terminal = [&](const Eigen::Vector2i& c) {
      const double d = (map.CenterOf(c) - map.CenterOf(g)).norm();
      if (c == g || d <= p.goal_tolerance_m) return 0.0;
      return d <= p.goal_region_m ? 1.08239220029239396 * max_factor * d : kInf;
    };
    const auto dist = Dijkstra(map, factors, s);
    double best = kInf;
    for (int iy = 0; iy < sy; ++iy)
      for (int ix = 0; ix < sx; ++ix)
        if (factors[map.Index(ix, iy)] >= 0)
          best = std::min(best, dist[map.Index(ix, iy)] + terminal({ix, iy}));
    INFO("trial " << trial);
    if (factors[map.Index(s)] < 0 || best == kInf) {
      CHECK(r.status != PlanStatus::kFound);
      continue;
    }
    REQUIRE(r.status == PlanStatus::kFound);
    ++found;
    CHECK(r.cost + terminal(r.goal_cell) == doctest::Approx(best).epsilon(1e-9));
    CHECK((map.CenterOf(r.goal_cell) - map.CenterOf(g)).norm() <= p.goal_region_m + 1e-9);
    if (r.goal_cell != g) ++short_of_goal;
    if (factors[map.Index(g)] < 0) ++blocked_goal_reached;
  }
  CHECK(found > 150);
  CHECK(short_of_goal > 10);  // the region was used ...
  CHECK(blocked_goal_reached > 5);  // ... also where the goal itself is blocked
}

TEST_CASE("A* plans to the goal itself when free and stops short of one on a rock") {
  GridMap map({0.0, 0.0}, 0.1, 200, 100);
  map.AddLayer("cost", 0.0f);
  // a rock 0.6 m across at (15, 5)
  for (int iy = 0; iy < 100; ++iy)
    for (int ix = 0; ix < 200; ++ix)
      if ((map.CenterOf({ix, iy}) - Eigen::Vector2d(15.0, 5.0)).norm() < 0.3)
        map.at("cost", {ix, iy}) = 100.0f;
  AStarParams p;
  p.inflation_radius_m = 0.8;
  p.goal_region_m = 1.5;
  // free goal: the path ends on it
  const auto free = PlanAStar(map, "cost", {2.0, 5.0}, {10.0, 5.0}, p);
  REQUIRE(free.status == PlanStatus::kFound);
  CHECK((free.path_W.back() - Eigen::Vector2d(10.0, 5.0)).norm() < 1e-9);
  // a goal on the rock: the path ends at the edge of the inflation, the nearest reachable cell
  const auto on_rock = PlanAStar(map, "cost", {2.0, 5.0}, {15.0, 5.0}, p);
  REQUIRE(on_rock.status == PlanStatus::kFound);
  const double d = (on_rock.path_W.back() - Eigen::Vector2d(15.0, 5.0)).norm();
  CHECK(d >= 0.3 + 0.8 - 0.1);
  CHECK(d <= 1.5);
  CHECK(on_rock.path_W.back().x() < 15.0);  // on the near side, not around the rock
  // without the region, the goal is blocked
  p.goal_region_m = 0.0;
  CHECK(PlanAStar(map, "cost", {2.0, 5.0}, {15.0, 5.0}, p).status == PlanStatus::kGoalBlocked);
}

TEST_CASE("The distance transform equals brute force on a random binary grid") {
  std::mt19937_64 rng(3);
  std::bernoulli_distribution b(0.03);
  const int sx = 37, sy = 23;
  std::vector<bool> src(sx * sy);
  for (std::size_t i = 0; i < src.size(); ++i) src[i] = b(rng);
  const auto d2 = rover::nav::SquaredDistanceTransform(src, sx, sy);
  for (int i = 0; i < sx * sy; ++i) {
    double best = kInf;
    for (int j = 0; j < sx * sy; ++j)
      if (src[j]) {
        const int dx = i % sx - j % sx, dy = i / sx - j / sx;
        best = std::min(best, static_cast<double>(dx * dx + dy * dy));
      }
    CHECK(d2[i] == doctest::Approx(best));
  }
  const auto none = rover::nav::SquaredDistanceTransform(std::vector<bool>(12, false), 4, 3);
  for (float v : none) CHECK(std::isinf(v));
}

TEST_CASE("AStarParams::Validate names the bad field") {
  AStarParams p;
  p.cost_weight = -1.0;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("cost_weight"), std::invalid_argument);
  p = {};
  p.lethal_cost = 0.0;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("lethal_cost"), std::invalid_argument);
  p = {};
  p.inflation_radius_m = NAN;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("inflation_radius_m"),
                       std::invalid_argument);
}

TEST_CASE("An inflation band keeps A* paths off obstacles where there is room") {
  GridMap map({0, 0}, 0.1, 200, 100);
  map.AddLayer("cost", 0.0f);
  for (int iy = 0; iy <= 48; ++iy) map.at("cost", {100, iy}) = 100.0f;  // a wall from the south
  AStarParams p;
  p.cost_model = CostModel::kBinary;
  p.inflation_radius_m = 0.6;
  const Eigen::Vector2d start(2.05, 2.05), goal(18.05, 2.05);
  const auto closest = [&](const rover::nav::AStarResult& r) {
    double d = 1e9;
    for (const auto& q : r.path_W) d = std::min(d, (q - Eigen::Vector2d(10.05, 4.85)).norm());
    return d;
  };
  const rover::nav::AStarResult tight = PlanAStar(map, "cost", start, goal, p);
  p.inflation_band_m = 1.0;
  p.inflation_band_weight = 2.0;
  const rover::nav::AStarResult wide = PlanAStar(map, "cost", start, goal, p);
  REQUIRE(tight.status == PlanStatus::kFound);
  REQUIRE(wide.status == PlanStatus::kFound);
  // round the wall's tip: the plain path grazes the inflation, the banded one keeps a margin
  CHECK(closest(tight) < 0.75);
  CHECK(closest(wide) > 0.9);
  // a gap narrower than the band is still threaded
  GridMap gap = map;
  for (int iy = 62; iy < 100; ++iy) gap.at("cost", {100, iy}) = 100.0f;  // gap y 4.9 .. 6.2
  CHECK(PlanAStar(gap, "cost", start, goal, p).status == PlanStatus::kFound);
}

namespace {

TEST_CASE("A* sets off only in directions not blocked at the start, within the turn radius") {
  GridMap map({0.0, 0.0}, 0.1, 100, 100);
  map.AddLayer("cost", 0.0f);
  AStarParams params;
  params.cost_model = CostModel::kBinary;
  params.start_turn_radius_m = 1.0;
  AStarPlanner planner;
  const Eigen::Vector2d start(2.05, 5.05), goal(8.05, 5.05);
  // unconstrained: straight east
  const auto free = planner.Plan(map, "cost", start, goal, params);
  REQUIRE(free.status == PlanStatus::kFound);
  CHECK(free.cost == doctest::Approx(6.0).epsilon(1e-9));
  // east, north-east and south-east forbidden near the start: the path leaves north or south
  // first, and within 1 m of the start it never steps eastward
  rover::nav::PlanInputs inputs;
  inputs.start_blocked_directions = (1u << 0) | (1u << 1) | (1u << 7);
  const auto bent = planner.Plan(map, "cost", start, goal, params, inputs);
  REQUIRE(bent.status == PlanStatus::kFound);
  CHECK(bent.cost > 6.0 + 0.5);
  for (std::size_t i = 1; i < bent.cells.size(); ++i) {
    const Eigen::Vector2i from = bent.cells[i - 1], step = bent.cells[i] - from;
    const double d = (map.CenterOf(from) - map.CenterOf(bent.cells[0])).norm();
    if (d <= 1.0 + 1e-9) CHECK(step.x() <= 0);
  }
  // the rest of the path is free again: it ends at the goal
  CHECK(bent.cells.back() == *map.CellOf(goal));
}

}  // namespace

namespace rover::nav {
namespace {

TEST_CASE("Where an A* path changes direction, the tracks are clear at the headings between") {
  // random fields of straddle-only rocks (cost 90) on a 0.5 m grid for the default rover: at
  // every vertex but the start, a turn from one step's heading to the next sweeps the 22.5° bins
  // between, which must be clear there; without the sweep check some paths turn where not
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  AStarPlanner planner;
  int turns = 0, violations_swept = 0, violations_loose = 0, found = 0;
  auto violations = [&](const AStarResult& r, const std::vector<std::uint8_t>& masks,
                        const GridMap& map) {
    int bad = 0;
    for (std::size_t k = 1; k + 1 < r.cells.size(); ++k) {
      const Eigen::Vector2i a = r.cells[k] - r.cells[k - 1], b = r.cells[k + 1] - r.cells[k];
      if (a == b) continue;
      ++turns;
      const double ya = std::atan2(a.y(), a.x());
      const double d = std::remainder(std::atan2(b.y(), b.x()) - ya, 2.0 * std::numbers::pi);
      const int steps = static_cast<int>(std::lround(std::abs(d) / (std::numbers::pi / 8.0)));
      const Eigen::Vector2d c = map.CenterOf(r.cells[k]);
      for (int s = 0; s <= steps; ++s) {
        const double y = ya + (steps > 0 ? d * s / steps : 0.0);
        bad += !TracksClear(map, masks, c, std::cos(y), std::sin(y));
      }
    }
    return bad;
  };
  for (int trial = 0; trial < 40; ++trial) {
    GridMap map({0.0, 0.0}, 0.5, 40, 40);
    map.AddLayer("cost", 0.0f);
    const double density = 0.01 + 0.02 * u(rng);
    for (auto& c : map.layer("cost")) c = u(rng) < density ? 90.0f : 0.0f;
    AStarParams p;
    p.cost_model = CostModel::kBinary;
    p.straddle = testing::RoverTracks();
    const Eigen::Vector2d start(2.0 + 2.0 * u(rng), 2.0 + 16.0 * u(rng)),
        goal(16.0 + 2.0 * u(rng), 2.0 + 16.0 * u(rng));
    map.at("cost", *map.CellOf(start)) = 0.0f;
    p.check_turn_sweep = true;
    const AStarResult swept = planner.Plan(map, "cost", start, goal, p);
    const std::vector<std::uint8_t> masks = planner.straddle_masks();
    p.check_turn_sweep = false;
    const AStarResult loose = planner.Plan(map, "cost", start, goal, p);
    if (swept.status == PlanStatus::kFound) {
      ++found;
      violations_swept += violations(swept, masks, map);
      // the swept path is a path the loose search allows: it cannot be cheaper
      REQUIRE(loose.status == PlanStatus::kFound);
      CHECK(swept.cost >= loose.cost - 1e-9);
    }
    if (loose.status == PlanStatus::kFound) violations_loose += violations(loose, masks, map);
  }
  INFO("found ", found, ", turns ", turns, ", violations: swept ", violations_swept, ", loose ",
       violations_loose);
  CHECK(found >= 20);
  CHECK(turns > 100);
  CHECK(violations_swept == 0);
  CHECK(violations_loose > 0);  // the check has something to do on these fields
}
}  // namespace
}  // namespace rover::nav

namespace {
// the cost PlanInputs::seeds documents for a seed: its extra cost plus the straight line from
// the start, in half-cell steps, each at the factor of the cell it ends in
double SeedLineCost(const GridMap& map, const std::vector<float>& factors,
                    const Eigen::Vector2d& start_W, const rover::nav::PlanSeed& seed) {
  const Eigen::Vector2d d = seed.point_W - start_W;
  const int n = std::max(1, static_cast<int>(std::ceil(d.norm() / (0.5 * map.resolution_m()))));
  double g = seed.extra_cost;
  for (int k = 1; k <= n; ++k) {
    const auto c = map.CellOf(start_W + d * (static_cast<double>(k) / n));
    if (!c || factors[map.Index(*c)] < 0) return kInf;
    g += d.norm() / n * factors[map.Index(*c)];
  }
  return g;
}
}  // namespace

TEST_CASE("A* from seeds costs the cheapest seed plus Dijkstra's cost from it, on random grids") {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int> size(6, 30);
  std::uniform_real_distribution<double> extra(0.0, 3.0);
  int found = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int sx = size(rng), sy = size(rng);
    const GridMap map = RandomGrid(rng, sx, sy, 0.1);
    AStarParams p;
    p.cost_model = trial % 2 ? CostModel::kBinary : CostModel::kCostWeighted;
    p.escape_inflation_at_start = false;
    std::uniform_int_distribution<int> ux(0, sx - 1), uy(0, sy - 1);
    const Eigen::Vector2i s(ux(rng), uy(rng)), g(ux(rng), uy(rng));
    const auto factors = rover::nav::StepFactors(map, "cost", p);
    if (factors[map.Index(s)] < 0) continue;
    rover::nav::PlanInputs inputs;
    for (int k = 0; k < 4; ++k) {
      // within a few cells of the start, off the cell centres
      std::uniform_real_distribution<double> off(-0.35, 0.35);
      const Eigen::Vector2d q = map.CenterOf(s) + Eigen::Vector2d(off(rng), off(rng));
      if (map.CellOf(q)) inputs.seeds.push_back({q, extra(rng), 0xFF});
    }
    if (inputs.seeds.empty()) continue;  // no seeds: a plan from the start (tested above)
    const auto r = AStarPlanner().Plan(map, "cost", map.CenterOf(s), map.CenterOf(g), p, inputs);
    double best = kInf;
    int best_seed = -1;
    for (std::size_t k = 0; k < inputs.seeds.size(); ++k) {
      const double line = SeedLineCost(map, factors, map.CenterOf(s), inputs.seeds[k]);
      if (line == kInf) continue;
      const auto dist = Dijkstra(map, factors, *map.CellOf(inputs.seeds[k].point_W));
      if (line + dist[map.Index(g)] < best) {
        best = line + dist[map.Index(g)];
        best_seed = static_cast<int>(k);
      }
    }
    INFO("trial " << trial << " status " << static_cast<int>(r.status) << " seed " << r.seed
                  << " cost " << r.cost << " goal factor " << factors[map.Index(g)]);
    if (best == kInf || factors[map.Index(g)] < 0) {
      CHECK(r.status != PlanStatus::kFound);
      continue;
    }
    REQUIRE(r.status == PlanStatus::kFound);
    ++found;
    CHECK(r.cost == doctest::Approx(best).epsilon(1e-9));
    REQUIRE(r.seed >= 0);
    // the path runs start → the seed's exact point → …, from the seed's cell
    CHECK(r.path_W[0] == map.CenterOf(s));
    CHECK(r.path_W[1] == inputs.seeds[r.seed].point_W);
    CHECK(r.cells.front() == *map.CellOf(inputs.seeds[r.seed].point_W));
    (void)best_seed;
  }
  CHECK(found > 60);
}

TEST_CASE("A* leaves a seed only in its directions and drops a seed behind a lethal cell") {
  GridMap map({0, 0}, 0.1, 200, 100);
  map.AddLayer("cost", 0.0f);
  AStarParams p;
  p.cost_model = CostModel::kBinary;
  const Eigen::Vector2d start(5.05, 5.05), goal(15.05, 5.05);
  rover::nav::PlanInputs inputs;
  // seed 0: 1 m north, free to go east (0°) only; seed 1: 1 m east, allowed north (90°) only
  inputs.seeds.push_back({{5.05, 6.05}, 0.0, 0x01});
  inputs.seeds.push_back({{6.05, 5.05}, 0.0, 0x04});
  auto r = AStarPlanner().Plan(map, "cost", start, goal, p, inputs);
  REQUIRE(r.status == PlanStatus::kFound);
  // seed 1 is nearer the goal even with its first step north: 1 + 0.1 + octile(9, 0.1)
  CHECK(r.seed == 1);
  CHECK(r.cells[1] - r.cells[0] == Eigen::Vector2i(0, 1));
  CHECK(r.cost == doctest::Approx(1.0 + 0.1 + 8.9 + 0.1 * std::sqrt(2.0)).epsilon(1e-9));
  // a lethal cell on seed 1's line from the start: only seed 0 remains, leaving east
  map.layer("cost")[map.Index(*map.CellOf({5.55, 5.05}))] = 100.0f;
  r = AStarPlanner().Plan(map, "cost", start, goal, p, inputs);
  REQUIRE(r.status == PlanStatus::kFound);
  CHECK(r.seed == 0);
  CHECK(r.cells[1] - r.cells[0] == Eigen::Vector2i(1, 0));
  CHECK(r.cost == doctest::Approx(1.0 + 9.0 + 10 * 0.1 * std::sqrt(2.0)).epsilon(1e-9));
  // no usable seed: no path (the start cell is not a source then)
  inputs.seeds = {{{5.55, 5.05}, 0.0, 0xFF}, {{5.05, 6.05}, 0.0, 0x00}};
  CHECK(AStarPlanner().Plan(map, "cost", start, goal, p, inputs).status == PlanStatus::kNoPath);
}

namespace rover::nav {
namespace {

// a straddle-only cell (cost 90) at p
void PutRock(GridMap* map, const Eigen::Vector2d& p) { map->at("cost", *map->CellOf(p)) = 90.0f; }

// binary A* for the default rover's straddling tracks, and inputs with the 0.5 m start escape
AStarParams StraddlingParams() {
  AStarParams p;
  p.cost_model = CostModel::kBinary;
  p.straddle = testing::RoverTracks();
  return p;
}
PlanInputs EscapeInputs() {
  PlanInputs inputs;
  inputs.start_track_escape_m = 0.5;
  return inputs;
}

TEST_CASE("The start escape lets a rover the map shows on two rails move off them, exempting no other cell") {
  // the rover stands at (5.05, 5.05) heading east on two rails of straddle cells exactly under
  // its bare wheel tracks (its own 3.3 m): every step out of the start, at every heading bin,
  // meets a rail cell, so without the exemption the A* expands the start cell alone
  GridMap map({0.0, 0.0}, 0.1, 120, 100);
  map.AddLayer("cost", 0.0f);
  const Eigen::Vector2d start(5.05, 5.05), goal(11.05, 5.05);
  for (double x = 5.05 - 1.6; x <= 5.05 + 1.6 + 1e-9; x += 0.1)
    for (const double y : {5.05 - 1.4, 5.05 + 1.4}) PutRock(&map, {x, y});
  const AStarParams p = StraddlingParams();
  PlanInputs inputs = EscapeInputs();
  AStarPlanner planner;
  const AStarResult walled = planner.Plan(map, "cost", start, goal, p, inputs);
  CHECK(walled.status == PlanStatus::kNoPath);
  CHECK(walled.expansions == 1);
  StraddleParams bare = p.straddle;
  bare.margin_m = 0.0;
  inputs.start_exempt_cells = TrackObstacleCells(map, "cost", bare, MakePose2(5.05, 5.05, 0.0));
  REQUIRE(inputs.start_exempt_cells.size() == 2 * 33);
  CHECK(planner.Plan(map, "cost", start, goal, p, inputs).status == PlanStatus::kFound);
  // the exemption is the cells listed, no others: with the left rail's alone, the right rail
  // still meets every step
  std::vector<int> left;
  for (const int i : inputs.start_exempt_cells)
    if (map.CenterOf({i % map.size_x(), i / map.size_x()}).y() > 5.05) left.push_back(i);
  REQUIRE(left.size() == 33);
  inputs.start_exempt_cells = left;
  const AStarResult half = planner.Plan(map, "cost", start, goal, p, inputs);
  CHECK(half.status == PlanStatus::kNoPath);
  CHECK(half.expansions == 1);
}

TEST_CASE("The start escape clears a heading bin near the rover's own heading only where clear") {
  // a rock just off the front-left corner of a rover heading 10°: at the 0° bin the left track
  // covers it, at the exact heading it lies beyond the track's front end
  GridMap map({0.0, 0.0}, 0.1, 100, 100);
  map.AddLayer("cost", 0.0f);
  const Eigen::Vector2d start(5.05, 5.05);
  const double yaw = 10.0 * std::numbers::pi / 180.0;
  PutRock(&map, start + Eigen::Vector2d(1.6, 1.5));
  StraddleParams bare = testing::RoverTracks();
  bare.margin_m = 0.0;
  REQUIRE(!TracksClearAt(map, "cost", bare, MakePose2(start.x(), start.y(), 0.0)));
  REQUIRE(TracksClearAt(map, "cost", bare, MakePose2(start.x(), start.y(), yaw)));
  const AStarParams p = StraddlingParams();
  PlanInputs inputs = EscapeInputs();
  AStarPlanner planner;
  const int s = map.Index(*map.CellOf(start));
  planner.Plan(map, "cost", start, {9.05, 5.05}, p, inputs);
  CHECK((planner.straddle_masks()[s] & 1u) != 0);  // bin 0 blocked at the start cell
  inputs.start_heading_rad = yaw;
  planner.Plan(map, "cost", start, {9.05, 5.05}, p, inputs);
  CHECK((planner.straddle_masks()[s] & 1u) == 0);  // cleared: the exact heading is clear
  // the same with the reverse heading (backing away)
  inputs.start_heading_rad = yaw + std::numbers::pi;
  planner.Plan(map, "cost", start, {9.05, 5.05}, p, inputs);
  CHECK((planner.straddle_masks()[s] & 1u) == 0);
  // a heading 40° off the bin clears nothing there
  inputs.start_heading_rad = 40.0 * std::numbers::pi / 180.0;
  planner.Plan(map, "cost", start, {9.05, 5.05}, p, inputs);
  CHECK((planner.straddle_masks()[s] & 1u) != 0);
  // nor does the rover's heading where its exact tracks meet a rock too (one under the left
  // track's middle, which the 0° bin's track covers as well)
  PutRock(&map, start + Eigen::Vector2d(-1.4 * std::sin(yaw), 1.4 * std::cos(yaw)));
  REQUIRE(!TracksClearAt(map, "cost", bare, MakePose2(start.x(), start.y(), yaw)));
  inputs.start_heading_rad = yaw;
  planner.Plan(map, "cost", start, {9.05, 5.05}, p, inputs);
  CHECK((planner.straddle_masks()[s] & 1u) != 0);
}

}  // namespace
}  // namespace rover::nav
