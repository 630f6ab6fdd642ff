#include "sim/pose_estimator.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "sim/rover_sim.h"
#include "tests/sim/sim_fixtures.h"

namespace rover::sim {
namespace {

using testing::BoxRock;
using testing::PlaneTerrain;

TEST_CASE("The IMU at rest on flat ground measures g up and no rotation, within its biases") {
  const TerrainModel t = PlaneTerrain(12, 12);
  RoverSim sim(t, RoverModel{}, RoverSimParams{}, {6, 6, 0});
  sim.StepTo(3.0);
  Eigen::Vector3d acc = Eigen::Vector3d::Zero(), gyro = Eigen::Vector3d::Zero();
  int n = 0;
  while (sim.time_s() < 5.0) {
    sim.Step();
    if (sim.world().step_count() % 24 == 0)
      acc += sim.last_imu().accel_R_mps2, gyro += sim.last_imu().gyro_R_radps, ++n;
  }
  acc /= n;
  gyro /= n;
  CHECK((acc - Eigen::Vector3d(0, 0, 3.71)).norm() < 0.02);
  CHECK(gyro.norm() < 1e-4);
}

TEST_CASE("Dead reckoning drifts by less than 4 % of the distance on a 50 m drive with slip") {
  // a gentle slope and a few small rocks: slip and bumps, the errors odometry suffers
  TerrainModel t = PlaneTerrain(70, 14, 3.0);
  for (int k = 0; k < 10; ++k)
    t.rocks.push_back(BoxRock(k,
                              {12.0 + 5.0 * k, 7.0 + ((k % 2) ? 1.4 : -1.4),
                               std::tan(3.0 * M_PI / 180) * (12.0 + 5.0 * k)},
                              0.3, 0.3, 0.12));
  RoverSim sim(t, RoverModel{}, RoverSimParams{}, {5, 7, 0});
  sim.SetCommand({2.0, 0.0});
  while (sim.truth().X_WR.translation().x() < 55.0 && sim.time_s() < 60.0)
    REQUIRE(sim.Step() == StepStatus::kOk);
  const double distance = sim.truth().X_WR.translation().x() - 5.0;
  const double error =
      (sim.estimate().X_WR.translation() - sim.truth().X_WR.translation()).head<2>().norm();
  const double yaw_error = std::abs(sim.estimate().yaw_rad() - sim.truth().yaw_rad());
  MESSAGE("drive " << distance << " m: position error " << error
                   << " m = " << error / distance * 100 << " m per 100 m; heading error "
                   << yaw_error * 180 / M_PI << " deg");
  CHECK(distance > 45.0);
  CHECK(error / distance < 0.04);  // measured 2.4 m per 100 m: slip on the 3 deg slope
  CHECK(error > 0.0);              // the estimate is not the truth
  CHECK(yaw_error < 0.5 * M_PI / 180);
}

// angle between the estimate's up axis and the world's (its tilt error on a level rover), degrees
double TiltErrorDeg(const PoseEstimate& e) {
  return std::acos(std::clamp(e.X_WR.linear()(2, 2), -1.0, 1.0)) * 180.0 / M_PI;
}

TEST_CASE("The attitude filter trusts the gyro over a moving rover's apparent vertical: an "
          "unmodelled acceleration for 2 s tilts the estimate by a tenth of its error, and a "
          "tilt error still decays with the filter's 20 s time constant") {
  constexpr double kG = 3.71, kDt = 0.01;  // Mars gravity; the IMU's 100 Hz
  const RoverModel model;
  REQUIRE(model.odometry.attitude_gain == doctest::Approx(kDt / 20.0));
  std::mt19937_64 rng(7);
  const WheelEncoders still;  // the wheels stand: the odometry sees no motion
  ImuSample imu;
  auto run = [&](PoseEstimator* est, const Eigen::Vector3d& accel_R, double seconds) {
    for (int i = 0; i < static_cast<int>(std::lround(seconds / kDt)); ++i) {
      imu.t_s += kDt;
      imu.accel_R_mps2 = accel_R;
      est->Update(imu, still, kDt, rng);
    }
  };
  // a level rover whose accelerometer reads 0.2 m/s² forward that the wheels do not show (a
  // slide, a push): the apparent vertical leans by atan(0.2 / 3.71) = 3.09°
  PoseEstimator est(model, Eigen::Isometry3d::Identity(), kG, rng);
  const double lean_deg = std::atan2(0.2, kG) * 180.0 / M_PI;
  run(&est, {0.2, 0.0, kG}, 2.0);
  // 3.09° · (1 − e^(−2/20)) = 0.29°; a 2 s time constant would give 1.96°
  CHECK(TiltErrorDeg(est.estimate()) ==
        doctest::Approx(lean_deg * (1.0 - std::exp(-0.1))).epsilon(0.05));
  CHECK(TiltErrorDeg(est.estimate()) < 0.1 * lean_deg);
  // the disturbance over, the true vertical pulls the estimate back: e^(−3) after 60 s
  const double after_disturbance = TiltErrorDeg(est.estimate());
  run(&est, {0.0, 0.0, kG}, 60.0);
  CHECK(TiltErrorDeg(est.estimate()) ==
        doctest::Approx(after_disturbance * std::exp(-3.0)).epsilon(0.05));
  // an accelerometer reading far from g (a bump, a hard brake) is not used at all
  PoseEstimator gated(model, Eigen::Isometry3d::Identity(), kG, rng);
  run(&gated, {1.5, 0.0, kG}, 2.0);
  CHECK(TiltErrorDeg(gated.estimate()) < 1e-9);
}

TEST_CASE("The estimate counts the heading change turned, both ways, and the distance driven") {
  const TerrainModel t = PlaneTerrain(20, 20);
  RoverSim sim(t, RoverModel{}, RoverSimParams{}, {10, 10, 0});
  sim.StepTo(2.0);  // settle
  const double turned0 = sim.estimate().turned_rad;
  const double yaw0 = sim.estimate().yaw_rad();
  // the estimate's own heading path, step by step: |Δyaw| summed, on level ground
  double path = 0.0, last = yaw0;
  auto step_until = [&](auto done, double t_max) {
    while (!done() && sim.time_s() < t_max) {
      REQUIRE(sim.Step() == StepStatus::kOk);
      path += std::abs(std::remainder(sim.estimate().yaw_rad() - last, 2.0 * M_PI));
      last = sim.estimate().yaw_rad();
    }
  };
  // a turn on the spot left, then as far right, then stand
  sim.SetCommand({0.0, 0.3});
  step_until([&] { return sim.estimate().yaw_rad() - yaw0 >= 1.0; }, 20.0);
  sim.SetCommand({0.0, -0.3});
  step_until([&] { return sim.estimate().yaw_rad() - yaw0 <= 0.0; }, 40.0);
  sim.SetCommand({0.0, 0.0});
  const double t_end = sim.time_s() + 2.0;
  step_until([] { return false; }, t_end);
  const double turned = sim.estimate().turned_rad - turned0;
  MESSAGE("turned " << turned << " rad; heading path " << path << " rad; net "
                    << sim.estimate().yaw_rad() - yaw0);
  CHECK(path > 2.0);  // 1 rad each way at least (the rover overshoots as it stops)
  CHECK(turned == doctest::Approx(path).epsilon(0.02));  // not the net change
  CHECK(std::abs(sim.estimate().yaw_rad() - yaw0) < 0.3);
  CHECK(sim.estimate().distance_m < 0.5);  // turning on the spot drives (nearly) nowhere
}

TEST_CASE("The slip prediction follows the wheel-soil law: slower uphill, faster downhill, "
          "crabbing downhill across a slope") {
  OdometryParams p;  // μ 0.6, slip at peak 0.15, v_ref 0.25 m/s
  p.believed_rolling_resistance = 0.06;  // a soil whose resistance loads the contact
  auto pitched = [](double nose_up_deg) {  // +y axis rotation by -pitch raises the nose
    return Eigen::AngleAxisd(-nose_up_deg * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  };
  const Eigen::Vector3d u(1.0, 0.0, 0.0);
  // level: the rolling resistance alone, slip 0.15 × 0.06 / 0.6 = 0.015
  CHECK(PredictedGroundVelocity(p, Eigen::Matrix3d::Identity(), u).x() ==
        doctest::Approx(1.0 / 1.015));
  // 10° up: slip 0.15 (tan 10° + 0.06) / 0.6; 10° down: 0.15 (0.06 − tan 10°) / 0.6 < 0
  const double up = 0.15 * (std::tan(10 * M_PI / 180) + 0.06) / 0.6;
  const double down = 0.15 * (0.06 - std::tan(10 * M_PI / 180)) / 0.6;
  CHECK(PredictedGroundVelocity(p, pitched(10), u).x() == doctest::Approx(1.0 / (1 + up)));
  CHECK(PredictedGroundVelocity(p, pitched(-10), u).x() == doctest::Approx(1.0 / (1 + down)));
  CHECK(PredictedGroundVelocity(p, pitched(-10), u).x() > 1.0);
  // backing down the same 10° slope (nose up, moving tail first) is the downhill case
  CHECK(PredictedGroundVelocity(p, pitched(10), -u).x() == doctest::Approx(-1.0 / (1 + down)));
  // beyond the friction's reach the slip is clamped at the peak: 40° up, v = 1 / 1.15
  CHECK(PredictedGroundVelocity(p, pitched(40), u).x() == doctest::Approx(1.0 / 1.15));
  // below the reference speed the law is an offset: v = u − slip · v_ref
  const Eigen::Vector3d slow(0.1, 0.0, 0.0);
  CHECK(PredictedGroundVelocity(p, pitched(10), slow).x() == doctest::Approx(0.1 - up * 0.25));
  // standing or turning on the spot: nothing to predict
  CHECK(PredictedGroundVelocity(p, pitched(10), Eigen::Vector3d::Zero()).norm() == 0.0);
  // across a 10° slope falling to the rover's left (+y): it crabs left at tan(0.15 tan 10° / 0.6)
  const Eigen::Matrix3d rolled =
      Eigen::AngleAxisd(-10 * M_PI / 180, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Vector3d crab = PredictedGroundVelocity(p, rolled, u);
  CHECK(crab.y() > 0.0);
  CHECK(crab.y() / crab.x() == doctest::Approx(std::tan(0.15 * std::tan(10 * M_PI / 180) / 0.6)));
}

TEST_CASE("On a 20° descent the slip prediction keeps dead reckoning within 3 % of the distance, "
          "where the wheels' spin alone errs by 10 %") {
  const TerrainModel t = PlaneTerrain(40, 14, -20.0, 20.0);
  double error_pct[2] = {0, 0};
  for (int predict = 0; predict < 2; ++predict) {
    RoverModel m;
    m.odometry.predict_slip = predict == 1;
    RoverSim sim(t, m, RoverSimParams{}, {5, 7, 0});
    sim.SetCommand({2.0, 0.0});
    while (sim.truth().X_WR.translation().x() < 35.0 && sim.time_s() < 30.0)
      REQUIRE(sim.Step() == StepStatus::kOk);
    const double distance = sim.truth().X_WR.translation().x() - 5.0;
    error_pct[predict] =
        100 * (sim.estimate().X_WR.translation() - sim.truth().X_WR.translation()).head<2>().norm() /
        distance;
  }
  MESSAGE("20 deg descent at 2 m/s: " << error_pct[0] << " % of the distance on the wheels' spin, "
                                      << error_pct[1] << " % with the slip prediction");
  CHECK(error_pct[0] > 8.0);
  CHECK(error_pct[1] < 3.0);
}

}  // namespace
}  // namespace rover::sim
