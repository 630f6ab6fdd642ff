#include "sim/pose_estimator.h"

#include <doctest/doctest.h>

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

}  // namespace
}  // namespace rover::sim
