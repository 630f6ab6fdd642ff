#include "sim/pose_estimator.h"

#include <doctest/doctest.h>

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

}  // namespace
}  // namespace rover::sim
