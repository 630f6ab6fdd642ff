#include "nav/bspline.h"

#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "nav/astar.h"
#include "nav/pose2.h"

using rover::nav::CubicBSpline;
using rover::nav::MakePose2;

TEST_CASE("A cubic B-spline is C2 at every knot and interpolates its end points") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-10, 10);
  std::vector<Eigen::Vector2d> ctrl;
  for (int i = 0; i < 12; ++i) ctrl.emplace_back(u(rng), u(rng));
  const CubicBSpline s(ctrl);
  REQUIRE(s.num_segments() == 11);
  for (int k = 0; k + 1 < s.num_segments(); ++k) {
    for (int d = 0; d <= 2; ++d) {
      INFO("knot " << k + 1 << " derivative " << d);
      const Eigen::Vector2d left = s.Evaluate(k, 1.0, d), right = s.Evaluate(k + 1, 0.0, d);
      CHECK((left - right).norm() < 1e-12 * (1 + left.norm()));
    }
  }
  CHECK((s.At(0.0) - ctrl.front()).norm() < 1e-12);
  CHECK((s.At(s.num_segments()) - ctrl.back()).norm() < 1e-12);
  // leaves along the first control leg with zero curvature
  const Eigen::Vector2d d0 = s.Evaluate(0, 0.0, 1);
  CHECK(d0.normalized().dot((ctrl[1] - ctrl[0]).normalized()) == doctest::Approx(1.0));
  CHECK(s.Curvature(0, 0.0) == doctest::Approx(0.0).epsilon(1e-12));
  // the derivative of the position matches a finite difference inside a segment
  const double h = 1e-6;
  const Eigen::Vector2d fd = (s.Evaluate(3, 0.4 + h) - s.Evaluate(3, 0.4 - h)) / (2 * h);
  CHECK((fd - s.Evaluate(3, 0.4, 1)).norm() < 1e-6);
}

TEST_CASE("A cubic B-spline stays within the convex hull bound of its control polygon") {
  // every segment lies in the hull of its 4 control points, so the curve is within the largest
  // second difference / 6 … of the polygon at the knots; check the hull property directly
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 20);
  std::vector<Eigen::Vector2d> ctrl;
  for (int i = 0; i < 8; ++i) ctrl.emplace_back(i * 3.0, u(rng));
  const CubicBSpline s(ctrl);
  double max_second_diff = 0;
  for (std::size_t i = 1; i + 1 < ctrl.size(); ++i)
    max_second_diff = std::max(max_second_diff, (ctrl[i - 1] - 2 * ctrl[i] + ctrl[i + 1]).norm());
  // at the knots the offset to the control point is exactly (P[i-1] - 2P[i] + P[i+1]) / 6
  for (int k = 1; k < s.num_segments(); ++k) {
    const Eigen::Vector2d expected = (ctrl[k - 1] - 2 * ctrl[k] + ctrl[k + 1]) / 6.0;
    CHECK((s.Evaluate(k, 0.0) - ctrl[k] - expected).norm() < 1e-12);
  }
  // and no sample is further from the polygon than half the largest second difference
  const auto samples = s.Sample(0.02);
  for (const auto& q : samples)
    CHECK(rover::nav::ProjectOntoPath(ctrl, q).distance_m <= max_second_diff / 2.0 + 1e-9);
}

TEST_CASE("The efficient-mode curve respects the minimum turn radius for goals all around") {
  rover::nav::CurvePathParams p;
  p.min_turn_radius_m = 3.0;
  for (int i = 0; i < 36; ++i) {
    const double a = i * M_PI / 18.0;
    for (double r : {1.0, 4.0, 15.0}) {
      const Eigen::Vector2d goal =
          Eigen::Vector2d(10, 5) + r * Eigen::Vector2d(std::cos(a), std::sin(a));
      const auto path = rover::nav::CurvePathToWaypoint(MakePose2(10, 5, 0.3), goal, p);
      INFO("goal angle " << a << " distance " << r);
      CHECK(path.max_curvature_per_m <= 1.0 / 3.0 + 1e-9);
      CHECK((path.path_W.front() - Eigen::Vector2d(10, 5)).norm() < 1e-12);
      CHECK((path.path_W.back() - goal).norm() < 1e-12);
      // leaves along the heading
      const Eigen::Vector2d first = path.path_W[1] - path.path_W[0];
      CHECK(first.normalized().dot(Eigen::Vector2d(std::cos(0.3), std::sin(0.3))) > 0.99);
      // an independent curvature check: discrete turning of the sampled path
      for (std::size_t k = 1; k + 1 < path.path_W.size(); ++k) {
        const Eigen::Vector2d a1 = path.path_W[k] - path.path_W[k - 1];
        const Eigen::Vector2d a2 = path.path_W[k + 1] - path.path_W[k];
        if (a1.norm() < 1e-3 || a2.norm() < 1e-3) continue;
        const double turn = std::abs(std::atan2(a1.x() * a2.y() - a1.y() * a2.x(), a1.dot(a2)));
        CHECK(turn / (0.5 * (a1.norm() + a2.norm())) <= 1.0 / 3.0 * 1.05);
      }
    }
  }
}

TEST_CASE("A straight-ahead waypoint gives a straight efficient path of the right length") {
  // radii and headings where rounding once turned "dead ahead" into a full circle
  for (double radius : {2.0, 3.4, 3.3333333333333335, 7.0})
    for (double yaw : {0.0, 0.3, -2.0}) {
      rover::nav::CurvePathParams p;
      p.min_turn_radius_m = radius;
      const Eigen::Vector2d goal =
          Eigen::Vector2d(5, 10) + 30.0 * Eigen::Vector2d(std::cos(yaw), std::sin(yaw));
      const auto path = rover::nav::CurvePathToWaypoint(MakePose2(5, 10, yaw), goal, p);
      INFO("radius " << radius << " yaw " << yaw);
      CHECK(rover::nav::PathLength(path.path_W) == doctest::Approx(30.0).epsilon(1e-6));
      CHECK(path.max_curvature_per_m < 1e-6);
    }
}

TEST_CASE("Smoothing an A* path keeps every sample on free cells and near the input") {
  rover::nav::GridMap map({0, 0}, 0.1, 120, 80);
  map.AddLayer("cost", 0.0f);
  // two staggered walls force an S through the gap
  for (int iy = 0; iy < 55; ++iy) map.at("cost", {40, iy}) = 100.0f;
  for (int iy = 25; iy < 80; ++iy) map.at("cost", {80, iy}) = 100.0f;
  rover::nav::AStarParams ap;
  ap.cost_model = rover::nav::CostModel::kBinary;
  ap.inflation_radius_m = 0.3;
  rover::nav::AStarPlanner planner;
  const auto r = planner.Plan(map, "cost", {1.0, 1.0}, {11.0, 7.0}, ap);
  REQUIRE(r.status == rover::nav::PlanStatus::kFound);
  rover::nav::SmoothingParams sp;
  const auto s = rover::nav::SmoothPathInFreeSpace(r.path_W, map, planner.factors(), sp);
  CHECK(s.smoothed);
  for (const auto& q : s.path_W) {
    const auto c = map.CellOf(q);
    REQUIRE(c.has_value());
    CHECK(planner.factors()[map.Index(*c)] >= 0.0f);
    CHECK(rover::nav::ProjectOntoPath(r.path_W, q).distance_m <= sp.max_deviation_m + 1e-9);
  }
  CHECK((s.path_W.front() - r.path_W.front()).norm() < 1e-9);
  CHECK((s.path_W.back() - r.path_W.back()).norm() < 1e-9);
  // smoother than the staircase: its largest turn per metre is far below the raw 45° corners
  CHECK(s.max_curvature_per_m < 10.0);
}

TEST_CASE("CurvePathParams and SmoothingParams validate their fields") {
  rover::nav::CurvePathParams c;
  c.control_spacing_m = 0.0;
  CHECK_THROWS_WITH_AS(c.Validate(), doctest::Contains("control_spacing_m"), std::invalid_argument);
  rover::nav::SmoothingParams s;
  s.max_deviation_m = -1;
  CHECK_THROWS_WITH_AS(s.Validate(), doctest::Contains("max_deviation_m"), std::invalid_argument);
}
