#include "perception/odometry_scale.h"

#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>

using rover::perception::OdometryScale;
using rover::perception::OdometryScaleParams;
using rover::perception::ScanRegistration;

namespace {

// a fix at p_W (the estimate) that moves it by `shift`
ScanRegistration Fix(const Eigen::Vector3d& p_W, const Eigen::Vector3d& shift) {
  ScanRegistration r;
  r.accepted = true;
  r.correction.pivot_W = p_W;
  r.correction.translation_m = shift;
  return r;
}

OdometryScaleParams On() {
  OdometryScaleParams p;
  p.enabled = true;
  return p;
}

// drives `legs` legs of `leg_m` true metres along a heading, the wheels reading `read` × the
// truth, each fix putting the estimate back on the truth; the scale learned is applied at once
double Drive(OdometryScale* scale, int legs, double leg_m, double read, double heading = 0.3) {
  const Eigen::Vector3d u(std::cos(heading), std::sin(heading), 0.0);
  Eigen::Vector3d truth(5.0, 5.0, 1.0);
  scale->Observe(truth, Fix(truth, Eigen::Vector3d::Zero()), 1.0);  // the first fix: no leg
  double applied = 1.0;
  for (int k = 0; k < legs; ++k) {
    const Eigen::Vector3d estimate = truth + applied * read * leg_m * u;
    truth += leg_m * u;
    if (scale->Observe(estimate, Fix(estimate, truth - estimate), applied))
      applied = scale->scale();
  }
  return applied;
}

}  // namespace

TEST_CASE("Wheels reading 2 % too much: the learned scale is the ratio of totals, tending to 1/1.02") {
  OdometryScale scale(On());  // prior 20 m at scale 1
  const double after100 = Drive(&scale, 100, 0.6, 1.02);
  // Σ raw = 100 · 0.612 m, Σ excess = 100 · (0.6 − 0.612) m
  CHECK(after100 == doctest::Approx(1.0 - 1.2 / (61.2 + 20.0)).epsilon(1e-9));
  CHECK(scale.legs_used() == 100);
  OdometryScale longer(On());
  CHECK(Drive(&longer, 5000, 0.6, 1.02) == doctest::Approx(1.0 / 1.02).epsilon(2e-4));
  // wheels reading true learn nothing; reading short, a factor above 1
  OdometryScale exact(On());
  CHECK(Drive(&exact, 200, 0.6, 1.0) == doctest::Approx(1.0).epsilon(1e-12));
  OdometryScale shortread(On());
  CHECK(Drive(&shortread, 5000, 0.6, 0.99) > 1.009);
}

TEST_CASE("Refused fixes, short and long legs do not count; the factor stays within max_abs") {
  OdometryScale scale(On());
  const Eigen::Vector3d p(0, 0, 0);
  ScanRegistration refused = Fix(p, {0.01, 0, 0});
  refused.accepted = false;
  CHECK_FALSE(scale.Observe(p, refused, 1.0));
  CHECK(scale.Observe(p, Fix(p, {0, 0, 0}), 1.0) == false);  // the first leg starts here
  // 5 cm: shorter than min_leg_m
  CHECK_FALSE(scale.Observe({0.05, 0, 0}, Fix({0.05, 0, 0}, {0, 0, 0}), 1.0));
  // 8 m since the last fix: longer than max_leg_m (fixes were refused between)
  CHECK_FALSE(scale.Observe({8.05, 0, 0}, Fix({8.05, 0, 0}, {-0.5, 0, 0}), 1.0));
  CHECK(scale.legs_used() == 0);
  CHECK(scale.scale() == 1.0);
  // a height correction says nothing about the horizontal scale
  CHECK(scale.Observe({9.05, 0, 0}, Fix({9.05, 0, 0}, {0, 0, 0.2}), 1.0));
  CHECK(scale.scale() == doctest::Approx(1.0));
  // wheels reading 30 % too much: clamped at 1 − max_abs
  OdometryScale wild(On());
  CHECK(Drive(&wild, 2000, 0.6, 1.3) == doctest::Approx(0.95));
}

TEST_CASE("Disabled (the default), the scale learns nothing") {
  OdometryScale off;
  CHECK(Drive(&off, 500, 0.6, 1.02) == 1.0);
  CHECK(off.legs_used() == 0);
}

TEST_CASE("OdometryScaleParams::Validate names the bad field") {
  OdometryScaleParams p;
  p.prior_m = 0.0;
  CHECK_THROWS_WITH_AS(OdometryScale{p}, doctest::Contains("prior_m"), std::invalid_argument);
  p = {};
  p.max_abs = 0.9;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("max_abs"), std::invalid_argument);
}
