#include "nav/trail.h"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace rover::nav {
namespace {

void Drive(Trail* trail, const Eigen::Vector2d& from, const Eigen::Vector2d& to, double step_m) {
  const double length = (to - from).norm();
  const int n = static_cast<int>(std::ceil(length / step_m));
  for (int i = 1; i <= n; ++i) trail->Add(from + (to - from) * (static_cast<double>(i) / n));
}

TEST_CASE("A trail keeps a point every spacing along the way driven, oldest first") {
  Trail trail;
  trail.Add({0, 0});
  Drive(&trail, {0, 0}, {5, 0}, 0.02);
  CHECK(trail.length_m() == doctest::Approx(5.0).epsilon(0.03));
  CHECK(trail.points().front().x() == doctest::Approx(0.0));
  CHECK(trail.points().back().x() == doctest::Approx(5.0).epsilon(0.03));
  // from 2 cm steps, a point each time the rover is 0.1 m on (0.10-0.12 m apart)
  for (std::size_t i = 1; i < trail.points().size(); ++i) {
    const double gap = (trail.points()[i] - trail.points()[i - 1]).norm();
    CHECK(gap >= 0.1 - 1e-9);
    CHECK(gap <= 0.12 + 1e-9);
  }
}

TEST_CASE("Standing still or turning on the spot adds nothing and erases nothing") {
  Trail trail;
  Drive(&trail, {0, 0}, {3, 0}, 0.05);
  const auto before = trail.points();
  // a turn on the spot: the odometry centre wobbles by a few centimetres
  for (int i = 0; i < 200; ++i) {
    const double a = 0.01 * i;
    trail.Add(Eigen::Vector2d(3.0, 0.0) + 0.03 * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  CHECK(trail.points().size() == before.size());
  CHECK(trail.length_m() == doctest::Approx(3.0).epsilon(0.02));
}

TEST_CASE("Backing along the trail cuts it back to where the rover is, with no spike") {
  Trail trail;
  Drive(&trail, {0, 0}, {4, 0}, 0.05);
  Drive(&trail, {4, 0}, {4, 3}, 0.05);  // 7 m, an L
  // back 1.2 m down the second leg, a few centimetres off it
  Drive(&trail, {4.03, 3.0}, {4.03, 1.8}, 0.05);
  CHECK(trail.length_m() == doctest::Approx(5.8).epsilon(0.02));
  CHECK(trail.points().back().y() == doctest::Approx(1.8).epsilon(0.02));
  // every point lies on the L: nothing of the way back was appended beyond it
  for (const auto& p : trail.points())
    CHECK(std::min(std::abs(p.y()), std::abs(p.x() - 4.0)) <= 0.031);
  // and driving on forward again grows it from there
  Drive(&trail, {4.0, 1.8}, {6.0, 1.8}, 0.05);
  CHECK(trail.length_m() == doctest::Approx(7.8).epsilon(0.02));
}

TEST_CASE("Back walks the trail from its end over the length asked, interpolating the last point") {
  Trail trail;
  Drive(&trail, {0, 0}, {4, 0}, 0.1);
  Drive(&trail, {4, 0}, {4, 3}, 0.1);
  const Path2 back = trail.Back(4.5);
  REQUIRE(back.size() >= 2);
  CHECK(back.front().x() == doctest::Approx(4.0));
  CHECK(back.front().y() == doctest::Approx(3.0));
  CHECK(PathLength(back) == doctest::Approx(4.5).epsilon(1e-6));
  CHECK(back.back().x() == doctest::Approx(2.5).epsilon(1e-6));
  CHECK(back.back().y() == doctest::Approx(0.0));
  // asked for more than there is: the whole trail
  CHECK(PathLength(trail.Back(100.0)) == doctest::Approx(trail.length_m()));
  CHECK(Trail().Back(3.0).empty());
}

TEST_CASE("A trail forgets what lies beyond its maximum length") {
  Trail trail(TrailParams{.max_length_m = 10.0});
  Drive(&trail, {0, 0}, {50, 0}, 0.05);
  CHECK(trail.length_m() <= 12.0 + 1e-9);
  CHECK(trail.length_m() >= 10.0 - 1e-9);
  CHECK(trail.points().back().x() == doctest::Approx(50.0).epsilon(0.01));
}

TEST_CASE("Trail parameters out of range are refused with the field named") {
  CHECK_THROWS_WITH_AS(Trail(TrailParams{.spacing_m = 0.0}), doctest::Contains("spacing_m"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(Trail(TrailParams{.max_length_m = 0.5}), doctest::Contains("max_length_m"),
                       std::invalid_argument);
}

}  // namespace
}  // namespace rover::nav
