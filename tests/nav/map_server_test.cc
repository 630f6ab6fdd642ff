#include "nav/map_server.h"

#include <doctest/doctest.h>

#include <cmath>
#include <optional>
#include <stdexcept>
#include <vector>

using rover::nav::GridMap;
using rover::nav::MapServer;
using rover::nav::Mode;
using rover::nav::Provenance;

namespace {

// a 1×1 local map at the global resolution covering global cell (2, 2) of a 0.5 m map
GridMap OneCell(float value) {
  GridMap local({1.0, 1.0}, 0.5, 1, 1);
  local.AddLayer("cost", value);
  return local;
}

}  // namespace

TEST_CASE("Map server merges by priority: a lower mode never overwrites a higher one") {
  struct Write {
    Mode mode;
    float value;
  };
  struct Row {
    const char* name;
    std::vector<Write> writes;
    float expected_cost;
    Provenance expected_source;
    double expected_time_s;  // time of the last accepted write
  };
  const std::vector<Row> table = {
      {"efficient alone", {{Mode::kEfficient, 10}}, 10, Provenance::kEfficient, 0},
      {"safe over efficient",
       {{Mode::kEfficient, 10}, {Mode::kSafe, 100}},
       100,
       Provenance::kSafe,
       1},
      {"efficient under safe",
       {{Mode::kSafe, 100}, {Mode::kEfficient, 0}},
       100,
       Provenance::kSafe,
       0},
      {"conservative over safe",
       {{Mode::kSafe, 100}, {Mode::kConservative, 30}},
       30,
       Provenance::kConservative,
       1},
      {"safe under conservative",
       {{Mode::kConservative, 30}, {Mode::kSafe, 100}},
       30,
       Provenance::kConservative,
       0},
      {"same mode overwrites its own",
       {{Mode::kSafe, 100}, {Mode::kSafe, 0}},
       0,
       Provenance::kSafe,
       1},
      {"conservative overwrites its own",
       {{Mode::kConservative, 70}, {Mode::kConservative, 20}},
       20,
       Provenance::kConservative,
       1},
      {"unknown local overwrites nothing",
       {{Mode::kSafe, 40}, {Mode::kSafe, -1}},
       40,
       Provenance::kSafe,
       0},
      {"chain keeps the highest",
       {{Mode::kEfficient, 5}, {Mode::kConservative, 60}, {Mode::kSafe, 0}, {Mode::kEfficient, 1}},
       60,
       Provenance::kConservative,
       1},
  };
  for (const auto& row : table) {
    INFO(row.name);
    MapServer server({0, 0}, 0.5, 10, 10);
    for (std::size_t k = 0; k < row.writes.size(); ++k)
      server.Merge(OneCell(row.writes[k].value), "cost", row.writes[k].mode,
                   static_cast<double>(k));
    CHECK(server.map().at("cost", {2, 2}) == row.expected_cost);
    CHECK(server.provenance({2, 2}) == row.expected_source);
    CHECK(server.updated_s({2, 2}) == row.expected_time_s);
    // neighbours untouched
    CHECK(server.map().at("cost", {3, 2}) == rover::nav::kUnknownCost);
    CHECK(server.provenance({3, 2}) == Provenance::kNone);
    CHECK(std::isnan(server.updated_s({3, 2})));
  }
}

TEST_CASE("Map server keeps satellite priors below every mode and fills only known cells") {
  MapServer server({0, 0}, 1.0, 4, 4);
  GridMap prior({0, 0}, 2.0, 1, 2);  // covers x < 2, y < 4
  prior.AddLayer("cost", 20.0f);
  prior.at("cost", {0, 1}) = rover::nav::kUnknownCost;
  server.InitialiseFromPrior(prior, "cost", 0.0);
  CHECK(server.map().at("cost", {1, 1}) == 20.0f);
  CHECK(server.provenance({1, 1}) == Provenance::kPrior);
  CHECK(server.map().at("cost", {1, 3}) == rover::nav::kUnknownCost);  // prior unknown there
  CHECK(server.map().at("cost", {3, 0}) == rover::nav::kUnknownCost);  // outside the prior
  GridMap local({0, 0}, 1.0, 1, 1);
  local.AddLayer("cost", 0.0f);
  const auto stats = server.Merge(local, "cost", Mode::kEfficient, 5.0);
  CHECK(stats.written == 1);
  CHECK(server.provenance({0, 0}) == Provenance::kEfficient);
  // a prior after the mission started does not overwrite mode data
  server.InitialiseFromPrior(prior, "cost", 6.0);
  CHECK(server.map().at("cost", {0, 0}) == 0.0f);
}

TEST_CASE("Map server merges finer local maps by the cell maximum and coarser ones by lookup") {
  MapServer server({0, 0}, 0.5, 8, 8);
  // 0.1 m conservative map over [1, 2) × [1, 2): one rock cell in global cell (2, 3)
  GridMap fine({1.0, 1.0}, 0.1, 10, 10);
  fine.AddLayer("cost", 10.0f);
  fine.at("cost", {2, 7}) = 100.0f;  // centre (1.25, 1.75)
  fine.at("cost", {9, 0}) = rover::nav::kUnknownCost;
  const auto s = server.Merge(fine, "cost", Mode::kConservative, 2.0);
  CHECK(s.written == 4);
  CHECK(server.map().at("cost", {2, 3}) == 100.0f);
  CHECK(server.map().at("cost", {3, 2}) == 10.0f);  // one unknown among 25 known cells
  CHECK(server.map().at("cost", {1, 1}) == rover::nav::kUnknownCost);
  // a 1 m safe map: each 0.5 m cell looks up the coarse cell holding its centre
  MapServer s2({0, 0}, 0.5, 8, 8);
  GridMap coarse({0, 0}, 1.0, 2, 2);
  coarse.AddLayer("cost", 0.0f);
  coarse.at("cost", {1, 0}) = 100.0f;
  CHECK(s2.Merge(coarse, "cost", Mode::kSafe, 1.0).written == 16);
  CHECK(s2.map().at("cost", {2, 0}) == 100.0f);
  CHECK(s2.map().at("cost", {3, 1}) == 100.0f);
  CHECK(s2.map().at("cost", {1, 1}) == 0.0f);
}

TEST_CASE("Map server windows are binarised for the safe mode and costs for the others") {
  MapServer server({0, 0}, 0.5, 20, 20);
  GridMap local({0, 0}, 0.5, 20, 20);
  local.AddLayer("cost", 30.0f);
  local.at("cost", {10, 10}) = 70.0f;
  local.at("cost", {11, 10}) = rover::nav::kUnknownCost;
  server.Merge(local, "cost", Mode::kConservative, 0.0);
  const GridMap safe = server.Window({5.25, 5.25}, 4.0, 0.5, Mode::kSafe);
  const GridMap cons = server.Window({5.25, 5.25}, 4.0, 0.5, Mode::kConservative);
  REQUIRE(safe.size_x() == 8);
  const auto cell = safe.CellOf({5.25, 5.25});
  REQUIRE(cell.has_value());
  CHECK(safe.at("cost", *cell) == 100.0f);                     // 70 ≥ safe_obstacle_cost 50
  CHECK(safe.at("cost", *safe.CellOf({4.25, 4.25})) == 0.0f);  // 30 < 50
  CHECK(safe.at("cost", *safe.CellOf({5.75, 5.25})) == rover::nav::kUnknownCost);
  CHECK(cons.at("cost", *cons.CellOf({5.25, 5.25})) == 70.0f);
  CHECK(cons.at("cost", *cons.CellOf({4.25, 4.25})) == 30.0f);
  // off the global map: lethal (the mission area ends), or unknown when configured so; a
  // coarser window takes the maximum it covers
  const GridMap edge = server.Window({0.0, 0.0}, 2.0, 0.5, Mode::kConservative);
  CHECK(edge.at("cost", {0, 0}) == rover::nav::kLethalCost);
  CHECK(edge.at("cost", {1, 1}) == rover::nav::kLethalCost);
  CHECK(edge.at("cost", {2, 2}) == 30.0f);  // the first cell inside
  CHECK(edge.at("cost", {3, 3}) == 30.0f);
  rover::nav::MapServerParams open_edge;
  open_edge.outside_lethal = false;
  MapServer unfenced({0, 0}, 0.5, 20, 20, open_edge);
  unfenced.Merge(local, "cost", Mode::kConservative, 0.0);
  CHECK(unfenced.Window({0.0, 0.0}, 2.0, 0.5, Mode::kConservative).at("cost", {0, 0}) ==
        rover::nav::kUnknownCost);
  const GridMap coarse = server.Window({5.0, 5.0}, 2.0, 1.0, Mode::kConservative);
  CHECK(coarse.at("cost", *coarse.CellOf({5.25, 5.25})) == 70.0f);
}

TEST_CASE("Safe windows keep the safe mode's own straddle cells, other modes' are binarised") {
  rover::nav::MapServerParams params;
  params.safe_straddle_cost = 90.0;
  MapServer server({0, 0}, 0.1, 100, 100, params);
  GridMap safe_local({0, 0}, 0.5, 4, 4);  // coarser than the global map: lookup per cell
  safe_local.AddLayer("cost", 0.0f);
  safe_local.at("cost", {1, 1}) = 90.0f;  // a rock to straddle, seen by the safe mode
  safe_local.at("cost", {2, 1}) = 100.0f;
  server.Merge(safe_local, "cost", Mode::kSafe, 0.0);
  GridMap cons_local({5, 5}, 0.1, 10, 10);
  cons_local.AddLayer("cost", 0.0f);
  cons_local.at("cost", {2, 2}) = 95.0f;  // a costly cell from the conservative mode
  server.Merge(cons_local, "cost", Mode::kConservative, 0.0);
  const GridMap w = server.Window({5.0, 5.0}, 10.0, 0.5, Mode::kSafe);
  CHECK(w.at("cost", *w.CellOf({0.75, 0.75})) == 90.0f);
  CHECK(w.at("cost", *w.CellOf({1.25, 0.75})) == 100.0f);
  CHECK(w.at("cost", *w.CellOf({5.25, 5.25})) == 100.0f);  // 95 ≥ 50, not the safe mode's
  CHECK(w.at("cost", *w.CellOf({3.25, 3.25})) == rover::nav::kUnknownCost);
  // off: every cell binarised
  MapServer plain({0, 0}, 0.1, 100, 100);
  plain.Merge(safe_local, "cost", Mode::kSafe, 0.0);
  const GridMap b = plain.Window({5.0, 5.0}, 10.0, 0.5, Mode::kSafe);
  CHECK(b.at("cost", *b.CellOf({0.75, 0.75})) == 100.0f);
}

TEST_CASE("Map server path check runs at 1 Hz and raises the replan signal on collision") {
  MapServer server({0, 0}, 0.5, 40, 40);
  const rover::nav::Path2 path{{1, 5}, {19, 5}};
  struct Step {
    double t_s;
    bool add_rock;  // a safe-mode map puts a rock at (10, 5) before this step
    bool due;
    bool collision;
    bool replan_after;
    bool acknowledge;
  };
  const std::vector<Step> steps = {
      {0.0, false, true, false, false, false},  // first check always due
      {0.5, true, false, false, false, false},  // rock added but not due yet
      {1.0, false, true, true, true, false},    // due: collision, replan raised
      {1.2, false, false, false, true, true},   // not due; planner acknowledges
      {2.1, false, true, true, true, false},    // still blocked: raised again
  };
  for (const auto& s : steps) {
    INFO("t = " << s.t_s);
    if (s.add_rock) {
      GridMap rock({10, 5}, 0.5, 1, 1);
      rock.AddLayer("cost", 100.0f);
      server.Merge(rock, "cost", Mode::kSafe, s.t_s);
    }
    CHECK(server.PathCheckDue(s.t_s) == s.due);
    const auto check = server.CheckPathIfDue(s.t_s, path);
    CHECK(check.has_value() == s.due);
    if (check) {
      CHECK(check->collision == s.collision);
      if (check->collision) CHECK(check->first_blocked_arc_m == doctest::Approx(9.0).epsilon(0.03));
    }
    CHECK(server.replan_requested() == s.replan_after);
    if (s.acknowledge) server.ClearReplanRequest();
  }
  // the footprint radius finds a rock beside the path
  rover::nav::MapServerParams p;
  p.check_radius_m = 1.0;
  MapServer wide({0, 0}, 0.5, 40, 40, p);
  GridMap rock({10, 5.6}, 0.5, 1, 1);
  rock.AddLayer("cost", 100.0f);
  wide.Merge(rock, "cost", Mode::kSafe, 0.0);
  CHECK(wide.CheckPath(path).collision);
  CHECK_FALSE(server.CheckPath({{1, 12}, {19, 12}}).collision);
  CHECK(server.CheckPath({{1, 12}, {19, 12}}).max_cost == rover::nav::kUnknownCost);
}

TEST_CASE("Map server checks a path at a given cost level and footprint radius") {
  // a straddle-level cell (99) centred 1.25 m beside a path along y = 5 (0.1 m cells)
  MapServer server({0, 0}, 0.1, 200, 100);
  GridMap rock({9.95, 6.2}, 0.1, 1, 1);
  rock.AddLayer("cost", 99.0f);
  server.Merge(rock, "cost", Mode::kConservative, 0.0);
  const rover::nav::Path2 path{{1, 5}, {19, 5}};
  // the map server's own check (lethal only, no radius) does not see it
  CHECK_FALSE(server.CheckPath(path).collision);
  // the blind path's footprint does, from 99 up, within 1.6 m but not 1.0 m
  const auto hit = server.CheckPath(path, 99.0, 1.6);
  CHECK(hit.collision);
  CHECK(hit.max_cost == doctest::Approx(99.0));
  // first reached where the disc of 1.6 m first covers the cell centre: x = 10 - sqrt(1.6²-1.2²)
  CHECK(hit.first_blocked_arc_m == doctest::Approx(9.0 - std::sqrt(1.6 * 1.6 - 1.2 * 1.2)).epsilon(0.02));
  CHECK_FALSE(server.CheckPath(path, 100.0, 1.6).collision);
  CHECK_FALSE(server.CheckPath(path, 99.0, 1.0).collision);
}

TEST_CASE("Map server serves waypoints in order and never skips one not reached") {
  MapServer server({0, 0}, 1.0, 100, 100);
  server.SetWaypoints({{10, 0}, {20, 0}, {30, 0}});
  struct Row {
    Eigen::Vector2d p;
    int expected_index;
    bool changed;
    bool final;
  };
  const std::vector<Row> table = {
      {{0, 0}, 0, false, false},   {{25, 0}, 0, false, false},  // near #1 first does not count
      {{9, 1}, 1, true, false},    {{19.5, 0}, 2, true, true},
      {{29, 0.5}, 2, false, true},  // 1.1 m: inside waypoint_reached_m, not goal_reached_m
      {{29.7, 0.2}, 3, true, false},  // all passed
  };
  for (const auto& r : table) {
    INFO("at " << r.p.transpose());
    CHECK(server.AdvanceWaypoints(r.p) == r.changed);
    CHECK(server.current_waypoint_index() == r.expected_index);
    CHECK(server.IsFinalWaypoint() == r.final);
  }
  CHECK_FALSE(server.CurrentWaypoint().has_value());
  // reaching two at once (they are close together) passes both, in order
  server.SetWaypoints({{5, 5}, {5.5, 5}, {50, 50}});
  CHECK(server.AdvanceWaypoints({5.2, 5}));
  CHECK(server.current_waypoint_index() == 2);
  CHECK(*server.CurrentWaypoint() == Eigen::Vector2d(50, 50));
}

TEST_CASE("Map server gives up an intermediate waypoint on request, never the final one") {
  MapServer server({0, 0}, 1.0, 100, 100);
  server.SetWaypoints({{10, 0}, {20, 0}, {30, 0}});
  CHECK(server.SkipWaypoint());
  CHECK(server.current_waypoint_index() == 1);
  CHECK(*server.CurrentWaypoint() == Eigen::Vector2d(20, 0));
  CHECK(server.SkipWaypoint());
  CHECK(server.IsFinalWaypoint());
  CHECK_FALSE(server.SkipWaypoint());  // the goal stays
  CHECK(server.current_waypoint_index() == 2);
  CHECK(server.AdvanceWaypoints({29.6, 0}));
  CHECK_FALSE(server.SkipWaypoint());  // none left
  CHECK_FALSE(server.CurrentWaypoint().has_value());
}

TEST_CASE("Map server passes the goal when the navigation arrives at its path's end, only then") {
  MapServer server({0, 0}, 1.0, 100, 100);
  server.SetWaypoints({{10, 0}, {30, 0}});
  CHECK_FALSE(server.ArriveAtGoal());  // an intermediate waypoint is passed by distance alone
  CHECK(server.current_waypoint_index() == 0);
  CHECK(server.AdvanceWaypoints({9, 0}));
  CHECK_FALSE(server.AdvanceWaypoints({28.6, 0}));  // a goal on a rock: the A* ended 1.4 m off
  CHECK(server.ArriveAtGoal());
  CHECK_FALSE(server.CurrentWaypoint().has_value());
  CHECK_FALSE(server.ArriveAtGoal());  // none left
}

TEST_CASE("Costmap export follows OccupancyGrid and Nav2 conventions") {
  const std::vector<float> cost = {0, 1, 50, 98, 99, 100, -1};
  const auto occ = rover::nav::ToOccupancyData(cost);
  CHECK(occ == std::vector<std::int8_t>{0, 1, 50, 98, 99, 100, -1});
  const auto nav2 = rover::nav::ToNav2Costs(cost);
  CHECK(nav2 == std::vector<std::uint8_t>{0, 1, 127, 252, 253, 254, 255});
  GridMap map({0, 0}, 1.0, 2, 2);
  map.AddLayer("cost", 0.0f);
  map.at("cost", {0, 1}) = 100.0f;  // north-west cell: first in the image
  map.at("cost", {1, 0}) = -1.0f;
  const auto grey = rover::nav::CostToGreyImage(map, "cost");
  CHECK(grey == std::vector<std::uint8_t>{0, 254, 254, 205});
}

TEST_CASE("MapServerParams::Validate names the bad field") {
  rover::nav::MapServerParams p;
  p.path_check_period_s = 0;
  CHECK_THROWS_WITH_AS(MapServer({0, 0}, 1, 2, 2, p), doctest::Contains("path_check_period_s"),
                       std::invalid_argument);
}
