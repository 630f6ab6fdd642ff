#include "nav/motion_check.h"

#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>

#include "nav/pose2.h"
#include "nav/straddle.h"
#include "tests/nav/test_rover_tracks.h"

namespace rover::nav {
namespace {

StraddleParams Rover() { return testing::RoverTracks(); }

GridMap MapWithRock(const Eigen::Vector2d& rock_W) {
  GridMap map({0.0, 0.0}, 0.1, 200, 200);
  map.AddLayer("cost", 0.0f);
  map.layer("cost")[map.Index(*map.CellOf(rock_W))] = 95.0f;
  return map;
}

TEST_CASE("Projected poses follow the exact unicycle arc and sample a turn on the spot finely") {
  MotionCheckParams params;
  DriveCommand arc;
  arc.v_mps = 0.5;
  arc.omega_radps = 0.25;  // a 2 m radius
  const auto poses = ProjectCommand(MakePose2(0, 0, 0), arc, 2.0, params);
  REQUIRE(poses.size() == 20);
  for (const auto& X : poses) {  // on the circle of radius 2 about (0, 2)
    CHECK((X.translation() - Eigen::Vector2d(0, 2)).norm() == doctest::Approx(2.0).epsilon(1e-9));
  }
  CHECK(Yaw(poses.back()) == doctest::Approx(0.5));
  DriveCommand spin;
  spin.omega_radps = 2.0;
  const auto turned = ProjectCommand(MakePose2(1, 2, 0), spin, 0.9, params);
  CHECK(turned.size() == 18);  // 1.8 rad in steps of at most 0.1 rad, not 9 steps of 0.1 s
  for (const auto& X : turned) CHECK((X.translation() - Eigen::Vector2d(1, 2)).norm() < 1e-12);
  CHECK(Yaw(turned.back()) == doctest::Approx(1.8));
  CHECK(ProjectCommand(MakePose2(0, 0, 0), spin, 0.0, params).empty());
}

TEST_CASE("A turn on the spot that swings a rear wheel onto a rock just straddled is refused") {
  // the rock lies on the centre line 2.2 m behind the rover (the rear axle is 1.25 m behind):
  // driving on is clear, turning 90° on the spot sweeps a rear wheel through it
  const Eigen::Vector2d p(10.0, 10.0);
  const GridMap map = MapWithRock(p + Eigen::Vector2d(-2.2, 0.3));
  const Eigen::Isometry2d X = MakePose2(p.x(), p.y(), 0.0);
  MotionCheckParams params;
  DriveCommand ahead;
  ahead.v_mps = 0.5;
  CHECK(CommandClear(map, "cost", Rover(), X, ahead, 1.5, params));
  DriveCommand right;
  right.omega_radps = -0.3;
  CHECK_FALSE(CommandClear(map, "cost", Rover(), X, right, 1.5708 / 0.3, params));
  // a small turn (one heading bin or less) keeps the rock behind the tracks
  CHECK(CommandClear(map, "cost", Rover(), X, right, 0.15 / 0.3, params));
}

TEST_CASE("A command from a pose whose tracks are already blocked is not refused for that block") {
  const Eigen::Vector2d p(10.0, 10.0);
  const GridMap map = MapWithRock(p + Eigen::Vector2d(0.0, 1.4));  // under the left track now
  DriveCommand ahead;
  ahead.v_mps = 0.5;
  CHECK(CommandClear(map, "cost", Rover(), MakePose2(p.x(), p.y(), 0.0), ahead, 1.5,
                     MotionCheckParams{}));
  // and straddling off means nothing to check
  CHECK(CommandClear(map, "cost", StraddleParams{}, MakePose2(p.x(), p.y(), 0.0), ahead, 1.5,
                     MotionCheckParams{}));
}

TEST_CASE("MotionCheckParams::Validate names the bad field") {
  MotionCheckParams p;
  p.dt_s = 0.0;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("dt_s"), std::invalid_argument);
  p = {};
  p.horizon_s = 31.0;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("horizon_s"), std::invalid_argument);
}

}  // namespace
}  // namespace rover::nav

namespace rover::nav {
namespace {

TEST_CASE("Turn directions that swing a wheel over a rock are blocked, the others are free") {
  // a rock 2.24 m away behind and to the right (bearing −153°): a track covers it at bearings
  // of 41–51° and 129–139° either side, so turning right by 45° sweeps it in (bearing −108°),
  // turning left by 45° takes it round behind (bearing 162°)
  const Eigen::Vector2d p(10.0, 10.0);
  const GridMap map = MapWithRock(p + Eigen::Vector2d(-2.0, -1.0));
  const std::uint8_t blocked =
      BlockedTurnDirections(map, "cost", Rover(), MakePose2(p.x(), p.y(), 0.0), {});
  CHECK((blocked & 1u) == 0);         // straight on: no turn
  CHECK((blocked & (1u << 1)) == 0);  // 45° left
  CHECK((blocked & (1u << 7)) != 0);  // 45° right
  CHECK((blocked & (1u << 2)) != 0);  // 90° left crosses the band at 129–139°
  // nothing on the map: nothing blocked
  GridMap empty({0.0, 0.0}, 0.1, 200, 200);
  empty.AddLayer("cost", 0.0f);
  CHECK(BlockedTurnDirections(empty, "cost", Rover(), MakePose2(10, 10, 0.3), {}) == 0);
}

}  // namespace
}  // namespace rover::nav

namespace rover::nav {
namespace {

TEST_CASE(
    "With unknown_blocks a turn over unobserved ground is refused, the rover's own spot not") {
  GridMap map({0.0, 0.0}, 0.1, 200, 200);
  map.AddLayer("cost", 0.0f);
  const Eigen::Vector2d p(10.0, 10.0);
  // the rover's own footprint is unobserved (the sensors' blind spot): that never blocks
  for (int i = 0; i < map.num_cells(); ++i)
    if ((map.CenterOf(map.CellOfIndex(i)) - p).norm() < 1.2) map.layer("cost")[i] = -1.0f;
  const Eigen::Isometry2d X = MakePose2(p.x(), p.y(), 0.0);
  DriveCommand turn;
  turn.omega_radps = 0.3;
  DriveCommand ahead;
  ahead.v_mps = 0.5;
  CHECK(CommandClear(map, "cost", Rover(), X, turn, 1.0 / 0.3, {}, nullptr, true));
  // a patch of unknown ground where the rear left wheel swings to
  const Eigen::Vector2d patch = p + Eigen::Vector2d(-1.9, 0.9);
  for (int i = 0; i < map.num_cells(); ++i)
    if ((map.CenterOf(map.CellOfIndex(i)) - patch).norm() < 0.3) map.layer("cost")[i] = -1.0f;
  Eigen::Vector2d where;
  CHECK_FALSE(CommandClear(map, "cost", Rover(), X, turn, 1.0 / 0.3, {}, &where, true));
  CHECK((where - patch).norm() < 0.35);
  CHECK(CommandClear(map, "cost", Rover(), X, turn, 1.0 / 0.3, {}));            // unknown ignored
  CHECK(CommandClear(map, "cost", Rover(), X, ahead, 1.5, {}, nullptr, true));  // straight on
}

}  // namespace
}  // namespace rover::nav

namespace rover::nav {
namespace {

TEST_CASE("A turn checked with extra clearance judges the start pose with the plain tracks") {
  // a rock 0.15 m beyond the right track's outer edge (plus its 0.1 m margin): clear for the
  // plain tracks, inside a 0.2 m turn margin at the start pose already
  const Eigen::Vector2d p(10.0, 10.0);
  const GridMap map = MapWithRock(p + Eigen::Vector2d(-1.0, -(1.6 + 0.1 + 0.15)));
  StraddleParams wide = Rover();
  wide.margin_m += 0.2;
  const StraddleParams plain = Rover();
  const Eigen::Isometry2d X = MakePose2(p.x(), p.y(), 0.0);
  REQUIRE(TracksClearAt(map, "cost", plain, X));
  REQUIRE_FALSE(TracksClearAt(map, "cost", wide, X));
  DriveCommand right;  // the rear right wheel swings outward, over the rock
  right.omega_radps = -0.3;
  // judged by the wide tracks the start is blocked already, so nothing would be refused
  CHECK(CommandClear(map, "cost", wide, X, right, 1.0 / 0.3, {}));
  // judged by the plain tracks the start is clear, and the wide sweep meets the rock
  CHECK_FALSE(CommandClear(map, "cost", wide, X, right, 1.0 / 0.3, {}, nullptr, false, &plain));
}

PurePursuitParams Pursuit() {
  PurePursuitParams p;
  p.lookahead_gain_s = 0.0;
  p.min_lookahead_m = 1.0;
  p.max_lookahead_m = 1.0;
  return p;
}

TEST_CASE("A pursuit rollout on a straight path stays on it and keeps its heading") {
  const Path2 path{{0.0, 5.0}, {20.0, 5.0}};
  MotionCheckParams params;
  const auto poses =
      RolloutPursuit(MakePose2(2.0, 5.0, 0.0), path, 0.5, 0.5, Pursuit(), {}, 2.0, params);
  REQUIRE(poses.size() == 20);
  for (const auto& X : poses) {
    CHECK(X.translation().y() == doctest::Approx(5.0).epsilon(1e-9));
    CHECK(Yaw(X) == doctest::Approx(0.0).epsilon(1e-9));
  }
  CHECK(poses.back().translation().x() == doctest::Approx(3.0).epsilon(1e-9));  // 0.5 m/s × 2 s
}

TEST_CASE("A pursuit rollout from beside the path closes on it, unlike the constant first arc") {
  // 0.3 m left of the path: pure pursuit steers right at full lock and then straightens, so the
  // rollout ends nearer the path and nearer its heading than holding the first command would
  const Path2 path{{0.0, 5.0}, {20.0, 5.0}};
  const Eigen::Isometry2d X0 = MakePose2(2.0, 5.3, 0.0);
  MotionCheckParams params;
  const auto poses = RolloutPursuit(X0, path, 0.8, 0.8, Pursuit(), {}, 1.5, params);
  REQUIRE(!poses.empty());
  const double end_offset = std::abs(poses.back().translation().y() - 5.0);
  CHECK(end_offset < 0.2);
  PurePursuitState state;
  const auto first = PurePursuitStep(X0, path, 0.8, 0.8, Pursuit(), &state);
  const auto arc = ProjectCommand(X0, first.cmd, 1.5, params);
  CHECK(Yaw(arc.back()) < -0.25);  // the held arc keeps turning right
  CHECK(std::abs(Yaw(poses.back())) < std::abs(Yaw(arc.back())) - 0.1);
  CHECK(end_offset < std::abs(arc.back().translation().y() - 5.0));
  // the closed loop never crosses the path by more than a few centimetres
  for (const auto& X : poses) CHECK(X.translation().y() > 5.0 - 0.05);
}

TEST_CASE("A pursuit rollout stops at the path's end and is empty for an empty path") {
  const Path2 path{{0.0, 0.0}, {1.0, 0.0}};
  MotionCheckParams params;
  const auto poses =
      RolloutPursuit(MakePose2(0.0, 0.0, 0.0), path, 0.5, 0.5, Pursuit(), {}, 10.0, params);
  REQUIRE(!poses.empty());
  CHECK(poses.size() < 100);  // 10 s would be 100 steps
  CHECK(poses.back().translation().x() <= 1.0 + 0.05);
  CHECK(RolloutPursuit(MakePose2(0, 0, 0), Path2{}, 0.5, 0.5, Pursuit(), {}, 1.0, params).empty());
}

TEST_CASE("Poses are clear unless a track meets a rock, and the start pose's own block exempts") {
  const Eigen::Vector2d p(10.0, 10.0);
  // a rock under the right track 2.5 m ahead of the centre (the tracks reach 1.65 m)
  const GridMap map = MapWithRock(p + Eigen::Vector2d(2.5, -1.4));
  const Eigen::Isometry2d X = MakePose2(p.x(), p.y(), 0.0);
  MotionCheckParams params;
  DriveCommand ahead;
  ahead.v_mps = 0.8;
  Eigen::Vector2d blocking(0, 0);
  CHECK_FALSE(
      PosesClear(map, "cost", Rover(), X, ProjectCommand(X, ahead, 1.5, params), &blocking));
  CHECK((blocking - (p + Eigen::Vector2d(2.5, -1.4))).norm() < 0.1);
  CHECK(PosesClear(map, "cost", Rover(), X, ProjectCommand(X, ahead, 0.5, params)));  // 0.4 m
  // standing with the rock under the track already: driving on over it is not refused
  const Eigen::Isometry2d on = MakePose2(p.x() + 1.5, p.y(), 0.0);
  CHECK(PosesClear(map, "cost", Rover(), on, ProjectCommand(on, ahead, 1.5, params)));
}

TEST_CASE("A rover with a wheel on a mapped rock may move off it, but no wheel onto another rock") {
  // Gale multi seed 4: the rear wheel at the edge of a mapped rock; the turn on the spot that
  // swung it through the rest of the rock was allowed, since the start was blocked already
  const Eigen::Vector2d p(10.0, 10.0);
  GridMap map = MapWithRock(p + Eigen::Vector2d(0.0, 1.4));  // under the left track
  const Eigen::Isometry2d X = MakePose2(p.x(), p.y(), 0.0);
  MotionCheckParams params;
  DriveCommand ahead;
  ahead.v_mps = 0.5;
  DriveCommand right;
  right.omega_radps = -0.3;
  CHECK(CommandClear(map, "cost", Rover(), X, ahead, 1.5, params));
  CHECK(CommandClear(map, "cost", Rover(), X, right, 1.5708 / 0.3, params));
  // a second rock 2.2 m behind, which the turn swings a rear wheel through (as in the test of a
  // clear start above): refused now, though the start is blocked; driving ahead is still clear
  map.layer("cost")[map.Index(*map.CellOf(p + Eigen::Vector2d(-2.2, 0.3)))] = 95.0f;
  Eigen::Vector2d blocking(0, 0);
  CHECK_FALSE(CommandClear(map, "cost", Rover(), X, right, 1.5708 / 0.3, params, &blocking));
  CHECK((blocking - (p + Eigen::Vector2d(-2.2, 0.3))).norm() < 0.1);
  CHECK(CommandClear(map, "cost", Rover(), X, ahead, 1.5, params));
  // the cells under the bare tracks at a pose, each once
  const std::vector<int> under = TrackObstacleCells(map, "cost", Rover(), X);
  REQUIRE(under.size() == 1);
  CHECK(under[0] == map.Index(*map.CellOf(p + Eigen::Vector2d(0.0, 1.4))));
  CHECK(TrackObstacleCells(map, "cost", StraddleParams{}, X).empty());
}

}  // namespace
}  // namespace rover::nav

namespace rover::nav {
namespace {

TEST_CASE("The cells under a driven path's wheel tracks exempt a drive back along it, no others") {
  // the rover came east along y = 10 from x = 4 to x = 12; a cell since mapped under where its
  // left track ran (x = 7), and one 1 m outside the track
  GridMap map = MapWithRock({7.0, 11.4});
  const int on_track = map.Index(*map.CellOf({7.0, 11.4}));
  const Path2 came = {{4.0, 10.0}, {8.0, 10.0}, {12.0, 10.0}};
  std::vector<int> cells = PathTrackCells(map, "cost", Rover(), came);
  REQUIRE(cells.size() == 1);
  CHECK(cells[0] == on_track);
  // backing from x = 9, the rear of the left track (1.65 m behind the centre) reaches the cell
  const Eigen::Isometry2d X = MakePose2(9.0, 10.0, 0.0);
  DriveCommand back;
  back.v_mps = -0.3;
  const auto poses = ProjectCommand(X, back, 1.5, MotionCheckParams{});
  CHECK_FALSE(PosesClear(map, "cost", Rover(), X, poses));
  CHECK(PosesClear(map, "cost", Rover(), X, poses, nullptr, &cells));
  // a cell beyond where the way in began still refuses: the way in from x = 8 left the ground
  // from x = 6.35 back unvisited, and backing 0.9 m from x = 8.5 brings the track's rear to 5.95
  map.layer("cost")[map.Index(*map.CellOf({6.25, 11.4}))] = 95.0f;
  const Path2 came_from_8 = {{8.0, 10.0}, {12.0, 10.0}};
  cells = PathTrackCells(map, "cost", Rover(), came_from_8);
  CHECK(std::find(cells.begin(), cells.end(), on_track) != cells.end());
  CHECK(std::find(cells.begin(), cells.end(), map.Index(*map.CellOf({6.25, 11.4}))) ==
        cells.end());
  const Eigen::Isometry2d X2 = MakePose2(8.5, 10.0, 0.0);
  Eigen::Vector2d blocking(0, 0);
  CHECK_FALSE(PosesClear(map, "cost", Rover(), X2, ProjectCommand(X2, back, 3.0, {}), &blocking,
                         &cells));
  CHECK((blocking - Eigen::Vector2d(6.25, 11.4)).norm() < 0.1);
  CHECK(PathTrackCells(map, "cost", StraddleParams{}, came).empty());
  CHECK(PathTrackCells(map, "cost", Rover(), {{4.0, 10.0}}).empty());
}

}  // namespace
}  // namespace rover::nav
