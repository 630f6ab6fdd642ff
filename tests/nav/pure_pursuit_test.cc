#include "nav/pure_pursuit.h"

#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>

#include "nav/pose2.h"

using rover::nav::MakePose2;
using rover::nav::Path2;
using rover::nav::PurePursuitParams;
using rover::nav::PurePursuitState;

namespace {

// exact unicycle motion under a constant (v, ω) for dt
Eigen::Isometry2d Integrate(const Eigen::Isometry2d& X, double v, double w, double dt) {
  const double yaw = rover::nav::Yaw(X);
  Eigen::Vector2d p = X.translation();
  if (std::abs(w) < 1e-9) {
    p += v * dt * Eigen::Vector2d(std::cos(yaw), std::sin(yaw));
  } else {
    p += v / w *
         Eigen::Vector2d(std::sin(yaw + w * dt) - std::sin(yaw),
                         -std::cos(yaw + w * dt) + std::cos(yaw));
  }
  return MakePose2(p.x(), p.y(), yaw + w * dt);
}

struct TrackResult {
  double max_cross_track_m{0};  // after the first `settle_m` of travel
  double min_speed_mps{1e9};
  bool reached{false};
  double time_s{0};
};

// 10 Hz closed loop on the kinematic model; cross-track measured against `truth` (dense)
TrackResult Track(const Path2& path, const Path2& truth, Eigen::Isometry2d X, double speed,
                  const PurePursuitParams& p, double settle_m, double max_time_s) {
  TrackResult out;
  PurePursuitState state;
  double measured = 0.0, travelled = 0.0;
  for (double t = 0; t < max_time_s; t += 0.1) {
    const auto o = rover::nav::PurePursuitStep(X, path, speed, measured, p, &state);
    if (o.goal_reached) {
      out.reached = true;
      out.time_s = t;
      break;
    }
    if (travelled > settle_m) {
      out.max_cross_track_m = std::max(
          out.max_cross_track_m, rover::nav::ProjectOntoPath(truth, X.translation()).distance_m);
      if (o.remaining_m > p.approach_distance_m + 1)
        out.min_speed_mps = std::min(out.min_speed_mps, o.cmd.v_mps);
    }
    X = Integrate(X, o.cmd.v_mps, o.cmd.omega_radps, 0.1);
    measured = o.cmd.v_mps;
    travelled += o.cmd.v_mps * 0.1;
  }
  return out;
}

Path2 Arc(const Eigen::Vector2d& c, double r, double a0, double a1, double step) {
  Path2 out;
  const int n = static_cast<int>(std::ceil(std::abs(a1 - a0) * r / step));
  for (int i = 0; i <= n; ++i) {
    const double a = a0 + (a1 - a0) * i / n;
    out.push_back(c + r * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  return out;
}

}  // namespace

TEST_CASE("Pure pursuit steers left toward a carrot on its left") {
  PurePursuitState state;
  const auto o = rover::nav::PurePursuitStep(Eigen::Isometry2d::Identity(),
                                             {{0, 0}, {2, 2}, {4, 4}}, 1.0, 1.0, {}, &state);
  CHECK(o.cmd.curvature_per_m > 0.0);
  CHECK(o.cmd.omega_radps == doctest::Approx(o.cmd.v_mps * o.cmd.curvature_per_m));
}

TEST_CASE("Pure pursuit curvature is 2y/d^2 toward the carrot and clamps behind the rover") {
  PurePursuitParams p;
  p.min_lookahead_m = 2.0;
  p.max_lookahead_m = 2.0;
  p.max_curvature_per_m = 10.0;
  PurePursuitState state;
  // the rover 1 m left of a straight path along +x: carrot at (x0 + ~2, 0)
  const auto o =
      rover::nav::PurePursuitStep(MakePose2(0, 1, 0), {{-10, 0}, {10, 0}}, 1.0, 1.0, p, &state);
  const Eigen::Vector2d c = o.carrot_W - Eigen::Vector2d(0, 1);
  CHECK(o.cmd.curvature_per_m == doctest::Approx(2 * c.y() / c.squaredNorm()));
  CHECK(o.cross_track_m == doctest::Approx(1.0));
  // facing away from the path: full lock toward it
  PurePursuitState s2;
  p.max_curvature_per_m = 0.5;
  const auto back =
      rover::nav::PurePursuitStep(MakePose2(0, 0, M_PI), {{0, 0}, {10, 0}}, 1.0, 0.0, p, &s2);
  CHECK(std::abs(back.cmd.curvature_per_m) == doctest::Approx(0.5));
}

TEST_CASE("Pure pursuit look-ahead follows gain times speed within its clamps") {
  PurePursuitParams p;
  p.lookahead_gain_s = 1.5;
  p.min_lookahead_m = 1.0;
  p.max_lookahead_m = 4.0;
  const Path2 path{{0, 0}, {100, 0}};
  for (const auto& [speed, expected] : {std::pair{0.2, 1.0}, {2.0, 3.0}, {5.0, 4.0}}) {
    PurePursuitState s;
    const auto o = rover::nav::PurePursuitStep(MakePose2(0, 0, 0), path, 2.0, speed, p, &s);
    CHECK(o.lookahead_m == doctest::Approx(expected));
  }
}

TEST_CASE("Pure pursuit on a kinematic rover converges onto a 10 m circle from 1 m off") {
  PurePursuitParams p;
  p.max_curvature_per_m = 0.5;
  p.regulated_min_radius_m = 4.0;
  const Path2 circle = Arc({0, 0}, 10.0, -M_PI / 2, 1.5 * M_PI - 0.2, 0.2);
  const Path2 truth = Arc({0, 0}, 10.0, -M_PI / 2, 1.5 * M_PI, 0.01);
  // on the circle the pure-pursuit arc is the circle itself: exact up to the polyline chords
  const auto on = Track(circle, truth, MakePose2(0, -10, 0), 2.0, p, 0.0, 100.0);
  CHECK(on.reached);
  CHECK(on.max_cross_track_m < 0.01);
  // 1 m inside and 0.3 rad off: converged within 0.05 m after 10 m of travel
  const auto off = Track(circle, truth, MakePose2(0, -9, 0.3), 2.0, p, 10.0, 100.0);
  CHECK(off.reached);
  CHECK(off.max_cross_track_m < 0.05);
  MESSAGE("circle R=10 m at 2 m/s: max cross-track " << on.max_cross_track_m << " m on it, "
                                                     << off.max_cross_track_m
                                                     << " m after 10 m from 1 m off");
}

TEST_CASE("Pure pursuit tracks an S-curve of two 6 m arcs at 2 m/s, slowing in the turns") {
  PurePursuitParams p;
  p.max_curvature_per_m = 0.5;
  p.regulated_min_radius_m = 8.0;
  Path2 s = Arc({0, 6}, 6.0, -M_PI / 2, 0.0, 0.1);  // left turn, ends at (6, 6) heading north
  const Path2 second = Arc({12, 6}, 6.0, M_PI, M_PI / 2, 0.1);  // right turn to (12, 12) east
  s.insert(s.end(), second.begin() + 1, second.end());
  s.push_back({20, 12});
  const auto r =
      Track(s, rover::nav::ResamplePath(s, 0.01), MakePose2(0, 0, 0), 2.0, p, 0.0, 100.0);
  CHECK(r.reached);
  CHECK(r.max_cross_track_m < 0.15);
  // regulated to about 6 m / 8 m of the target speed in the arcs
  CHECK(r.min_speed_mps < 0.8 * 2.0);
  MESSAGE("S-curve R=6 m at 2 m/s: max cross-track " << r.max_cross_track_m << " m, min speed "
                                                     << r.min_speed_mps << " m/s");
}

TEST_CASE("Pure pursuit stops within the goal tolerance and slows on the approach") {
  PurePursuitParams p;
  p.approach_distance_m = 2.0;
  p.goal_tolerance_m = 0.3;
  PurePursuitState s;
  const Path2 path{{0, 0}, {10, 0}};
  const auto far = rover::nav::PurePursuitStep(MakePose2(5, 0, 0), path, 2.0, 2.0, p, &s);
  const auto near = rover::nav::PurePursuitStep(MakePose2(9, 0, 0), path, 2.0, 2.0, p, &s);
  const auto at = rover::nav::PurePursuitStep(MakePose2(9.8, 0, 0), path, 2.0, 2.0, p, &s);
  CHECK(far.cmd.v_mps == doctest::Approx(2.0));
  CHECK(near.cmd.v_mps == doctest::Approx(1.0));
  CHECK(at.goal_reached);
  CHECK(at.cmd.v_mps == 0.0);
}

TEST_CASE("PurePursuitParams::Validate names the bad field") {
  PurePursuitParams p;
  p.max_lookahead_m = 0.5;  // below min_lookahead_m
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("max_lookahead_m"), std::invalid_argument);
  p = {};
  p.goal_tolerance_m = 0;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("goal_tolerance_m"), std::invalid_argument);
}

TEST_CASE(
    "Pure pursuit turns on the spot toward a path 90 degrees off and drives on at half the angle") {
  PurePursuitParams p;
  p.rotate_min_angle_rad = 0.785398;
  p.rotate_yaw_rate_radps = 0.3;
  p.max_curvature_per_m = 1.2;
  const Path2 path{{0, 0}, {0, 10}};  // straight up the y axis; the rover faces +x
  Eigen::Isometry2d X = MakePose2(0, 0, 0);
  PurePursuitState state;
  double moved = 0.0, t = 0.0;
  bool drove = false;
  for (; t < 30.0 && !drove; t += 0.1) {
    const auto o = rover::nav::PurePursuitStep(X, path, 0.5, 0.0, p, &state);
    if (!o.rotating_in_place) {
      drove = true;
      // it leaves the spot once the error fell below half the threshold (hysteresis)
      CHECK(std::abs(o.heading_error_rad) < 0.5 * 0.785398 + 0.03);
      CHECK(o.cmd.v_mps > 0.0);
      break;
    }
    CHECK(o.cmd.v_mps == 0.0);
    CHECK(o.cmd.omega_radps > 0.0);  // the path is on the left
    CHECK(o.cmd.omega_radps <= 0.3 + 1e-12);
    const Eigen::Isometry2d next = Integrate(X, o.cmd.v_mps, o.cmd.omega_radps, 0.1);
    moved += (next.translation() - X.translation()).norm();
    X = next;
  }
  REQUIRE(drove);
  CHECK(moved == doctest::Approx(0.0));
  // a 90° error at 0.3 rad/s, slowing as 2·error below 0.15 rad: between 3.9 and 6 s
  CHECK(t > 3.9);
  CHECK(t < 6.0);
}

TEST_CASE("Pure pursuit with turning on the spot off arcs at the curvature clamp instead") {
  PurePursuitParams p;
  p.max_curvature_per_m = 1.2;
  PurePursuitState state;
  const auto o =
      rover::nav::PurePursuitStep(MakePose2(0, 0, 0), {{0, 0}, {0, 10}}, 0.5, 0.0, p, &state);
  CHECK_FALSE(o.rotating_in_place);
  CHECK(o.cmd.v_mps > 0.0);
  CHECK(o.cmd.curvature_per_m == doctest::Approx(1.2));
}

TEST_CASE(
    "With a curvature look-ahead, an offset from a straight path keeps full speed while a bend "
    "still slows the rover by its own radius") {
  PurePursuitParams p;
  p.lookahead_gain_s = 1.5;
  p.min_lookahead_m = 1.0;
  p.max_lookahead_m = 2.0;
  p.max_curvature_per_m = 0.5;
  p.regulated_min_radius_m = 4.0;
  const Path2 straight{{0, 0}, {30, 0}};
  // 0.2 m to the side of a straight path at 0.5 m/s: the carrot 1 m ahead reads as a 2.6 m turn
  PurePursuitState s0;
  const auto steer = rover::nav::PurePursuitStep(MakePose2(5, 0.2, 0), straight, 0.5, 0.5, p, &s0);
  const double carrot_radius = (1.0 + 0.04) / (2 * 0.2);  // d² / 2y
  CHECK(steer.cmd.v_mps == doctest::Approx(0.5 * carrot_radius / 4.0).epsilon(0.02));
  p.curvature_lookahead_m = 3.0;
  PurePursuitState s1;
  const auto reg = rover::nav::PurePursuitStep(MakePose2(5, 0.2, 0), straight, 0.5, 0.5, p, &s1);
  // the point 3 m along: radius (9 + 0.04) / 0.4 = 22.6 m, above the 4 m: no regulation
  CHECK(reg.cmd.v_mps == doctest::Approx(0.5));
  // the steering itself is unchanged
  CHECK(reg.cmd.curvature_per_m == doctest::Approx(steer.cmd.curvature_per_m));
  // on a 2.5 m circle, tangent to it, the point 3 m along lies on the circle: radius 2.5 m
  const Path2 circle = Arc({0, 2.5}, 2.5, -M_PI / 2, M_PI / 2, 0.05);
  PurePursuitState s2;
  const auto bend = rover::nav::PurePursuitStep(MakePose2(0, 0, 0), circle, 0.5, 0.5, p, &s2);
  CHECK(bend.cmd.v_mps == doctest::Approx(0.5 * 2.5 / 4.0).epsilon(0.02));
  CHECK_THROWS_WITH_AS(
      [&] {
        PurePursuitParams bad = p;
        bad.curvature_lookahead_m = 51.0;
        bad.Validate();
      }(),
      doctest::Contains("curvature_lookahead_m"), std::invalid_argument);
}

TEST_CASE("With a cross-track slowing, a rover off its path slows by the margin over its offset") {
  PurePursuitParams p;
  p.min_lookahead_m = 1.0;
  p.max_lookahead_m = 2.0;
  p.regulated_min_radius_m = 4.0;
  p.curvature_lookahead_m = 3.0;
  p.cross_track_slow_m = 0.1;
  const Path2 straight{{0, 0}, {30, 0}};
  auto speed_at = [&](double offset_m) {
    PurePursuitState s;
    return rover::nav::PurePursuitStep(MakePose2(5, offset_m, 0), straight, 0.5, 0.5, p, &s)
        .cmd.v_mps;
  };
  CHECK(speed_at(0.05) == doctest::Approx(0.5));         // within the margin: full speed
  CHECK(speed_at(0.2) == doctest::Approx(0.5 * 0.1 / 0.2));  // twice the margin: half speed
  CHECK(speed_at(0.4) == doctest::Approx(0.5 * 0.1 / 0.4));
  p.cross_track_slow_m = 0.0;
  CHECK(speed_at(0.4) > 0.45);  // off: only the bend 3 m ahead regulates
  p.cross_track_slow_m = 11.0;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("cross_track_slow_m"),
                       std::invalid_argument);
}
