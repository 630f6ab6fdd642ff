#include "nav/start_seeds.h"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "nav/pose2.h"
#include "tests/nav/test_rover_tracks.h"

namespace rover::nav {
namespace {

GridMap EmptyMap() {
  GridMap map({0.0, 0.0}, 0.1, 200, 200);
  map.AddLayer("cost", 0.0f);
  return map;
}

}  // namespace

TEST_CASE("On open ground every heading gives a seed every half metre, turned the short way") {
  const GridMap map = EmptyMap();
  const StraddleParams tracks = testing::RoverTracks();
  StartSeedParams params;  // 32 headings, 0.5..3 m forward, 0.5..1.5 m backward
  const double yaw0 = 0.3;
  const StartSeeds out = ComputeStartSeeds(map, "cost", tracks, tracks, MakePose2(10, 10, yaw0),
                                           0.3, 5.0 / 3.0, MotionCheckParams{}, params);
  REQUIRE(out.motions.size() == 32u * (6 + 3));
  REQUIRE(out.seeds.size() == out.motions.size());
  for (std::size_t i = 0; i < out.motions.size(); ++i) {
    const StartMotion& m = out.motions[i];
    CHECK(std::abs(m.turn_rad) <= std::numbers::pi + 1e-9);
    CHECK(WrapAngle(yaw0 + m.turn_rad - m.heading_rad) == doctest::Approx(0.0).epsilon(1e-9));
    const Eigen::Vector2d expected =
        Eigen::Vector2d(10, 10) +
        m.distance_m * Eigen::Vector2d(std::cos(m.heading_rad), std::sin(m.heading_rad));
    CHECK((m.end_W - expected).norm() < 1e-9);
    CHECK(out.seeds[i].point_W == m.end_W);
    // a turn priced at the metres driven meanwhile, a backward metre at twice a forward one
    const double back = m.distance_m < 0 ? -m.distance_m : 0.0;
    CHECK(out.seeds[i].extra_cost ==
          doctest::Approx(std::abs(m.turn_rad) * 5.0 / 3.0 + back).epsilon(1e-9));
    CHECK(out.seeds[i].directions == DirectionsNear(m.heading_rad, std::numbers::pi / 4));
  }
}

TEST_CASE("A rock on the right track ahead ends the straight leg before the front wheel") {
  GridMap map = EmptyMap();
  // the right track's centre line runs 1.4 m right of the centre; the front wheels reach
  // 1.65 m ahead, the margin 0.1 m more, the cell's half-width 0.05 m: clear while the
  // centre stays behind 12.55 − 1.8 = 10.75
  map.layer("cost")[map.Index(*map.CellOf({12.55, 8.65}))] = 95.0f;
  const StraddleParams tracks = testing::RoverTracks();
  const StartSeeds out = ComputeStartSeeds(map, "cost", tracks, tracks, MakePose2(10.05, 10.05, 0),
                                           0.3, 1.0, MotionCheckParams{}, StartSeedParams{});
  double longest = 0.0;
  bool straight_ahead = false;
  for (const StartMotion& m : out.motions) {
    if (m.turn_rad != 0.0 || m.distance_m <= 0.0) continue;
    straight_ahead = true;
    longest = std::max(longest, m.distance_m);
  }
  CHECK(straight_ahead);
  CHECK(longest == doctest::Approx(0.5));
  // every leg is clear at its exact heading, all the way
  for (const StartMotion& m : out.motions)
    for (double s = 0.0; s <= std::abs(m.distance_m) + 1e-9; s += 0.1) {
      const Eigen::Vector2d p =
          Eigen::Vector2d(10.05, 10.05) +
          std::copysign(s, m.distance_m) *
              Eigen::Vector2d(std::cos(m.heading_rad), std::sin(m.heading_rad));
      CHECK(TracksClearAt(map, "cost", tracks, MakePose2(p.x(), p.y(), m.heading_rad)));
    }
}

TEST_CASE("A rover the map shows with a wheel on a rock gets legs off it, and none onto another") {
  GridMap map = EmptyMap();
  // a rock under the rear-left wheel (1.4 m left, 1.5 m behind the centre): every pose near the
  // start meets it, so the legs are judged as the drive will be (JudgeStart): off it is clear
  map.layer("cost")[map.Index(*map.CellOf({8.55, 11.45}))] = 95.0f;
  const StraddleParams tracks = testing::RoverTracks();
  const Eigen::Isometry2d X = MakePose2(10.05, 10.05, 0);
  REQUIRE(!TracksClearAt(map, "cost", tracks, X));
  const StartSeeds out = ComputeStartSeeds(map, "cost", tracks, tracks, X, 0.3, 1.0,
                                           MotionCheckParams{}, StartSeedParams{});
  double ahead = 0.0;
  for (const StartMotion& m : out.motions)
    if (m.turn_rad == 0.0 && m.distance_m > 0.0) ahead = std::max(ahead, m.distance_m);
  CHECK(ahead == doctest::Approx(3.0));  // straight ahead, the full leg
  // a second rock ahead of the front-right wheel ends that leg before it: only the cells under
  // the wheels at the start are exempt
  map.layer("cost")[map.Index(*map.CellOf({13.55, 8.65}))] = 95.0f;
  const StartSeeds two = ComputeStartSeeds(map, "cost", tracks, tracks, X, 0.3, 1.0,
                                           MotionCheckParams{}, StartSeedParams{});
  double ahead2 = 0.0;
  for (const StartMotion& m : two.motions)
    if (m.turn_rad == 0.0 && m.distance_m > 0.0) ahead2 = std::max(ahead2, m.distance_m);
  // the bare front wheel reaches 1.65 m ahead and the cell's half-width 0.05 m: clear while the
  // centre stays behind 13.55 - 1.7 = 11.85, i.e. 1.8 m of leg: seeds at 0.5, 1.0 and 1.5 m
  CHECK(ahead2 == doctest::Approx(1.5));
  // every leg is clear at its exact heading with the bare wheels, the first rock exempt
  StraddleParams bare = tracks;
  bare.margin_m = 0.0;
  const std::vector<int> exempt = TrackObstacleCells(map, "cost", bare, X);
  REQUIRE(exempt.size() == 1u);
  for (const StartMotion& m : two.motions)
    for (double s = 0.1; s <= std::abs(m.distance_m) + 1e-9; s += 0.1) {
      const Eigen::Vector2d p =
          Eigen::Vector2d(10.05, 10.05) +
          std::copysign(s, m.distance_m) *
              Eigen::Vector2d(std::cos(m.heading_rad), std::sin(m.heading_rad));
      CHECK(TracksClearAt(map, "cost", bare, MakePose2(p.x(), p.y(), m.heading_rad), nullptr,
                          nullptr, &exempt));
    }
}

TEST_CASE("Each seeded heading's turn is clear and each heading left out is refused both ways") {
  GridMap map = EmptyMap();
  // the rock behind and just left of the rover (as in the motion-check tests): a 90° turn to the
  // right swings a rear wheel through it
  const Eigen::Vector2d p(10.0, 10.0);
  map.layer("cost")[map.Index(*map.CellOf(p + Eigen::Vector2d(-2.2, 0.3)))] = 95.0f;
  const StraddleParams tracks = testing::RoverTracks();
  const Eigen::Isometry2d X = MakePose2(p.x(), p.y(), 0.0);
  StartSeedParams params;
  const StartSeeds out =
      ComputeStartSeeds(map, "cost", tracks, tracks, X, 0.3, 1.0, MotionCheckParams{}, params);
  const MotionCheckParams motion;
  const auto turn_clear = [&](double turn) {
    return CommandClear(map, "cost", tracks, X, {0.0, std::copysign(0.3, turn), 0.0},
                        std::abs(turn) / 0.3, motion, nullptr, true);
  };
  int left_out = 0;
  for (int i = 0; i < params.headings; ++i) {
    const double heading = WrapAngle(2.0 * std::numbers::pi * i / params.headings);
    bool seeded = false;
    for (const StartMotion& m : out.motions)
      if (std::abs(WrapAngle(m.heading_rad - heading)) < 1e-9) {
        seeded = true;
        if (m.turn_rad != 0.0) CHECK(turn_clear(m.turn_rad));
        CHECK(WrapAngle(m.turn_rad - heading) == doctest::Approx(0.0).epsilon(1e-9));
      }
    if (seeded || i == 0) continue;
    ++left_out;
    const double short_way = WrapAngle(heading);
    CHECK_FALSE(turn_clear(short_way));
    CHECK_FALSE(turn_clear(short_way - std::copysign(2.0 * std::numbers::pi, short_way)));
  }
  CHECK(left_out > 0);
  CHECK(left_out < params.headings - 2);
}

TEST_CASE("Start seed params validate with the field's name") {
  StartSeedParams p;
  p.headings = 2;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("headings"), std::invalid_argument);
  p = {};
  p.distance_step_m = 5.0;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("distance_step_m"), std::invalid_argument);
}

}  // namespace rover::nav
